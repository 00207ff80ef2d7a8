# viz/: offscreen rendering of run folders (VTK 9.1 on a Mesa EGL context, no display).
# Reads only run folders (through netfall_core's RunReader); the core knows nothing of it.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonTransforms
  FiltersCore FiltersSources FiltersGeneral
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  IOImage IOXML glew opengl)
find_package(Threads REQUIRED)

add_library(netfall_viz
  render.cpp
  scene.cpp
  camera.cpp
  egl_context.cpp
  output.cpp
  timeline.cpp
  export_vtk.cpp
)
target_include_directories(netfall_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# libEGL is opened with dlopen at run time (so a missing package gives a message, not a
# loader error); only its headers (libegl-dev) are needed to build.
target_link_libraries(netfall_viz PUBLIC netfall_core PRIVATE ${VTK_LIBRARIES} Threads::Threads ${CMAKE_DL_LIBS})
# VTK's object factories (OpenGL2 renderer, FreeType text) register through autoinit.
vtk_module_autoinit(TARGETS netfall_viz MODULES ${VTK_LIBRARIES})

# The test is built here, not by tests/CMakeLists.txt, because it needs netfall_viz; its
# source sits outside the tests/unit glob (tests/viz/render_test.cpp mirrors viz/render.cpp).
if(NETFALL_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
  # apps/progress.cpp too: its render bar is tested here (the apps are no library); the
  # command itself (NETFALL_BIN) for the progress output of `netfall render`, under a pty.
  add_executable(viz_render_test ${CMAKE_SOURCE_DIR}/tests/viz/render_test.cpp ${CMAKE_SOURCE_DIR}/apps/progress.cpp)
  target_include_directories(viz_render_test PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(viz_render_test PRIVATE netfall_viz netfall_core VTK::IOImage VTK::CommonDataModel
    GTest::gtest GTest::gtest_main util)
  target_compile_definitions(viz_render_test PRIVATE NETFALL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    NETFALL_BIN="$<TARGET_FILE:netfall>")
  gtest_discover_tests(viz_render_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endif()

# tests/bench/render_bench.cpp is picked up by the bench glob in tests/CMakeLists.txt, which
# links netfall_core only: add netfall_viz to that target once it exists (at the end of the
# top-level directory), or build it here when tests/ is not configured.
if(NETFALL_BENCH)
  function(netfall_viz_wire_bench)
    find_package(benchmark QUIET)
    if(NOT benchmark_FOUND)
      return()
    endif()
    if(NOT TARGET render_bench)
      add_executable(render_bench ${CMAKE_SOURCE_DIR}/tests/bench/render_bench.cpp)
      target_link_libraries(render_bench PRIVATE netfall_core benchmark::benchmark)
      target_compile_definitions(render_bench PRIVATE NETFALL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endif()
    target_link_libraries(render_bench PRIVATE netfall_viz)
  endfunction()
  cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL netfall_viz_wire_bench)
endif()
