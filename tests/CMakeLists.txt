find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per source file under unit/ and validation/, mirroring core/.
function(netfall_test name src)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE netfall_core GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${HDF5_C_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${HDF5_C_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    NETFALL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    NETFALL_BIN="$<TARGET_FILE:netfall>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${ARGN})
endfunction()

file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
foreach(src ${unit_tests})
  get_filename_component(n ${src} NAME_WE)
  netfall_test(${n} ${src} LABELS unit)
endforeach()
file(GLOB validation_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*_test.cpp)
foreach(src ${validation_tests})
  get_filename_component(n ${src} NAME_WE)
  netfall_test(${n} ${src} LABELS validation)
endforeach()

# Hard cases: impacts at the edge of the model's range (label `hard`, run in CI).
file(GLOB hard_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hard/*_test.cpp)
foreach(src ${hard_tests})
  get_filename_component(n ${src} NAME_WE)
  netfall_test(${n} ${src} LABELS hard TIMEOUT 600)
endforeach()

# Faults: signals, kills, two commands on a folder, full disk, read-only folder, damaged pairs (label `faults`, in CI).
file(GLOB fault_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/faults/*_test.cpp)
foreach(src ${fault_tests})
  get_filename_component(n ${src} NAME_WE)
  netfall_test(${n} ${src} LABELS faults TIMEOUT 300)
endforeach()

if(NETFALL_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
    foreach(src ${bench_srcs})
      get_filename_component(n ${src} NAME_WE)
      add_executable(${n} ${src})
      target_link_libraries(${n} PRIVATE netfall_core benchmark::benchmark)
      target_compile_definitions(${n} PRIVATE NETFALL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endforeach()
  endif()
endif()

# run.xdmf in the tools users open it with: meshio and ParaView's XDMF readers (pvbatch).
add_test(NAME Readers.XdmfInMeshioAndParaView
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readers/xdmf_readers_test.py $<TARGET_FILE:netfall> ${CMAKE_SOURCE_DIR})
set_tests_properties(Readers.XdmfInMeshioAndParaView PROPERTIES LABELS readers TIMEOUT 900)
