#include "qt_app.h"

#include <unistd.h>

#include <QApplication>
#include <QByteArray>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <sys/stat.h>

namespace nf::report {

namespace fs = std::filesystem;

void ensure_qt() {
  if (QCoreApplication* app = QCoreApplication::instance()) {
    if (!qobject_cast<QApplication*>(app))
      throw std::runtime_error("the dossier's charts need a QApplication, and the program made a " +
                               std::string(app->metaObject()->className()));
    return;
  }
  qputenv("QT_QPA_PLATFORM", "offscreen");
  if (qEnvironmentVariableIsEmpty("XDG_RUNTIME_DIR")) {
    const std::string dir = (fs::temp_directory_path() / ("runtime-" + std::to_string(getuid()))).string();
    ::mkdir(dir.c_str(), 0700);
    qputenv("XDG_RUNTIME_DIR", QByteArray::fromStdString(dir));
  }
  static int argc = 1;
  static char arg0[] = "netfall";
  static char* argv[] = {arg0, nullptr};
  new QApplication(argc, argv);
}

}  // namespace nf::report
