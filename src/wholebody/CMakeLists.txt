saki_add_module(wholebody
  SOURCES build.cc collision.cc plan_file.cc plots.cc problem.cc reachable.cc retime.cc solver.cc wholebody.cc
          worker.cc
  PUBLIC_DEPS saki::grounding saki::scene saki::robot saki::core)

saki_add_module_test(wholebody
  SOURCES test/problem_test.cc test/retime_test.cc test/wholebody_test.cc
  DEPS saki::wholebody saki::assembly saki::testing)
