saki_add_module(eval
  SOURCES statistics.cc trial.cc
  PUBLIC_DEPS saki::execution saki::sim saki::skill saki::core
  PRIVATE_DEPS mujoco::mujoco)

saki_add_module_test(eval
  SOURCES test/statistics_test.cc
  DEPS saki::eval saki::testing)
