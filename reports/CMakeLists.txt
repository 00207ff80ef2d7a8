# Dossier writers: the run folder -> dossier.html (mustache, self-contained) and dossier.pdf
# (QPdfWriter). Reads only the run folder (summary.json, run.h5, frames/*.png).
find_package(Qt6 REQUIRED COMPONENTS Core Gui Widgets)
# Debian 12's Qt6ChartsConfig.cmake needs Qt6OpenGLConfig.cmake (libqt6opengl6-dev), which
# qt6-charts-dev does not pull in. Without it, import the Charts library directly: it links
# its own Qt6OpenGL at run time, and the sources here include no OpenGL header (no <QtCharts>
# umbrella header).
find_package(Qt6Charts QUIET CONFIG)
if(NOT TARGET Qt6::Charts)
  find_library(NETFALL_QT6_CHARTS_LIB NAMES Qt6Charts REQUIRED)
  get_target_property(_nf_qt_inc Qt6::Widgets INTERFACE_INCLUDE_DIRECTORIES)
  find_path(NETFALL_QT6_CHARTS_INC QtCharts/QChart PATHS ${_nf_qt_inc}
    /usr/include/x86_64-linux-gnu/qt6 /usr/include/qt6 REQUIRED)
  add_library(Qt6::Charts SHARED IMPORTED)
  set_target_properties(Qt6::Charts PROPERTIES
    IMPORTED_LOCATION ${NETFALL_QT6_CHARTS_LIB}
    INTERFACE_INCLUDE_DIRECTORIES "${NETFALL_QT6_CHARTS_INC};${NETFALL_QT6_CHARTS_INC}/QtCharts"
    INTERFACE_LINK_LIBRARIES "Qt6::Widgets;Qt6::Gui;Qt6::Core")
  message(STATUS "reports: Qt6Charts imported from ${NETFALL_QT6_CHARTS_LIB} (no Qt6OpenGL CMake package)")
endif()

# Qt's PDF writer makes neither bookmarks nor internal links: libqpdf adds them to the file.
find_package(qpdf CONFIG QUIET)
if(NOT TARGET qpdf::libqpdf)
  message(FATAL_ERROR "reports: libqpdf (Debian package libqpdf-dev) is needed for the PDF dossier's bookmarks "
    "and links; bash .ci/setup installs it")
endif()

# The templates and the ETAG 27 table are compiled in (so an installed binary needs no
# source tree) and regenerated when they change; NETFALL_DOSSIER_TEMPLATES=DIR overrides
# them at run time.
set(_nf_tpl_dir ${CMAKE_SOURCE_DIR}/templates/dossier)
set(_nf_tpl_files ${_nf_tpl_dir}/dossier.html.mustache ${_nf_tpl_dir}/dossier.css ${_nf_tpl_dir}/etag27.json)
set(_nf_tpl_header ${CMAKE_CURRENT_BINARY_DIR}/generated/dossier_templates.h)
add_custom_command(OUTPUT ${_nf_tpl_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_nf_tpl_header} -DDIR=${_nf_tpl_dir}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_templates.cmake
  DEPENDS ${_nf_tpl_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_templates.cmake
  COMMENT "Embedding the dossier templates")

add_library(netfall_reports
  report.cpp
  etag27.cpp
  dossier.cpp
  checks.cpp
  kit.cpp
  histories.cpp
  document.cpp
  figures.cpp
  qt_app.cpp
  study_chart.cpp
  compare.cpp
  html_writer.cpp
  pdf_writer.cpp
  pdf_navigation.cpp
  ${_nf_tpl_header}
)
# Both "report.h" and "reports/report.h" resolve.
target_include_directories(netfall_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(netfall_reports PUBLIC netfall_core PRIVATE Qt6::Charts Qt6::Widgets Qt6::Gui Qt6::Core
  qpdf::libqpdf)
# POINTERHOLDER_TRANSITION=4: qpdf's headers without their deprecated PointerHolder.
target_compile_definitions(netfall_reports PRIVATE QT_NO_KEYWORDS POINTERHOLDER_TRANSITION=4)

# A stand-alone `netfall_report DIR [--test MEL|SEL] [PNG...]` for trying the writers before
# `netfall report` exists (not built by default).
add_executable(netfall_report EXCLUDE_FROM_ALL report_main.cpp)
target_link_libraries(netfall_report PRIVATE netfall_reports)

if(NETFALL_TESTS)
  # The root CMakeLists adds reports/ before it enables testing: enable it here so these
  # tests are registered (the root's enable_testing() then includes this directory).
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(report_test ${CMAKE_SOURCE_DIR}/tests/reports/report_test.cpp)
  target_link_libraries(report_test PRIVATE netfall_reports netfall_core Qt6::Gui Qt6::Core
    qpdf::libqpdf GTest::gtest GTest::gtest_main)
  target_compile_definitions(report_test PRIVATE QT_NO_KEYWORDS POINTERHOLDER_TRANSITION=4
    NETFALL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    NETFALL_BIN="$<TARGET_FILE:netfall>"
    NETFALL_REPORT_TEST_DATA="${CMAKE_CURRENT_BINARY_DIR}/report_test_data")
  gtest_discover_tests(report_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS reports TIMEOUT 300)
  # netfall compare: two quick runs of barrier_small compared (reports/compare.h, the CLI).
  add_executable(compare_test ${CMAKE_SOURCE_DIR}/tests/reports/compare_test.cpp)
  target_link_libraries(compare_test PRIVATE netfall_reports netfall_core Qt6::Gui Qt6::Core
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(compare_test PRIVATE QT_NO_KEYWORDS
    NETFALL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    NETFALL_BIN="$<TARGET_FILE:netfall>"
    NETFALL_COMPARE_TEST_DATA="${CMAKE_CURRENT_BINARY_DIR}/compare_test_data")
  gtest_discover_tests(compare_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS reports TIMEOUT 300)
endif()
