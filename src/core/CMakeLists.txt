saki_add_module(core
  SOURCES assets.cc error.cc format.cc interpolation.cc so3.cc se3.cc se2.cc json.cc json_codec.cc
          subprocess.cc svg.cc
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# json.h includes nlohmann/json_fwd.hpp only; the full header stays inside json.cc.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/version.h @ONLY)
target_include_directories(saki_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(saki_core PRIVATE SAKI_ASSET_DIR="${SAKI_ASSET_DIR}")
target_include_directories(saki_core SYSTEM PUBLIC $<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>)

saki_add_module_test(core
  SOURCES test/so3_test.cc test/se3_test.cc test/se2_test.cc test/json_test.cc
          test/json_codec_test.cc test/interpolation_test.cc
          test/subprocess_test.cc
  DEPS saki::core)
