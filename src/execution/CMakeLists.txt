saki_add_module(execution
  SOURCES estimator.cc executive.cc log_plot.cc run_log.cc
  PUBLIC_DEPS saki::wholebody saki::assembly saki::grounding saki::scene saki::robot saki::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

saki_add_module_test(execution
  SOURCES test/estimator_test.cc test/executive_test.cc
  DEPS saki::execution saki::sim saki::skill saki::testing nlohmann_json::nlohmann_json)
