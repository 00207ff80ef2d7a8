# The solver library: no VTK, no Qt.
# Every component kind is a file pair in components/ (registered in registry.cpp): the
# folder is globbed so a new kind needs no line here.
file(GLOB NETFALL_COMPONENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/components/*.cpp)
add_library(netfall_core
  model/builder.cpp
  model/state.cpp
  ${NETFALL_COMPONENT_SOURCES}
  contact/contact.cpp
  step/step.cpp
  model/stable_dt.cpp
  model/mass_scaling.cpp
  studies/accuracy.cpp
  studies/sensitivity.cpp
  step/energy.cpp
  procedures/observers.cpp
  procedures/relaxation.cpp
  procedures/runner.cpp
  measures/barrier.cpp
  measures/channel_filter.cpp
  scene/reader.cpp
  scene/scene.cpp
  io/run_file.cpp
  io/h5_util.cpp
  io/export_csv.cpp
  io/frame_mesh.cpp
  io/xdmf.cpp
  io/json_file.cpp
  io/run_folder.cpp
  io/recover.cpp
)
target_include_directories(netfall_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(netfall_core PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus
  nlohmann_json::nlohmann_json PRIVATE ${HDF5_C_LIBRARIES})
target_include_directories(netfall_core PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(netfall_core PRIVATE ${HDF5_C_DEFINITIONS})
