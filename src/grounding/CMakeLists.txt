saki_add_module(grounding
  SOURCES compile.cc correction.cc plots.cc set_down.cc targets.cc
  PUBLIC_DEPS saki::assembly saki::scene saki::skill saki::core)

saki_add_module_test(grounding
  SOURCES test/correction_test.cc test/compile_test.cc test/set_down_test.cc
  DEPS saki::grounding)
