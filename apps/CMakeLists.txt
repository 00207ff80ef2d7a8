add_executable(netfall netfall.cpp progress.cpp certify.cpp study.cpp signals.cpp export.cpp compare.cpp)
target_link_libraries(netfall PRIVATE netfall_core netfall_viz netfall_reports CLI11::CLI11)
target_include_directories(netfall PRIVATE ${CMAKE_SOURCE_DIR})
