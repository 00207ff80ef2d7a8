#pragma once
// The offscreen Qt application the charts need (QT_QPA_PLATFORM=offscreen).

namespace nf::report {

// Qt Charts draws through QGraphicsScene, which needs a QApplication: creates an offscreen
// one when the program has none (it lives until the program exits); throws
// std::runtime_error when the program made a QCoreApplication of another kind.
void ensure_qt();

}  // namespace nf::report
