add_executable(netfall netfall.cpp progress.cpp)
target_link_libraries(netfall PRIVATE netfall_core CLI11::CLI11)
