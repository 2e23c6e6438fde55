# Helpers shared by every module: warning flags, one library per module, one test binary per module.

set(SAKI_WARNINGS -Wall -Wextra -Werror -Wpedantic -Wshadow=local -Wnon-virtual-dtor)

# saki_add_module(NAME SOURCES ... DEPS ...): library saki_<NAME> built from src/<NAME>.
function(saki_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(saki_${name} ${ARG_SOURCES})
  add_library(saki::${name} ALIAS saki_${name})
  target_include_directories(saki_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(saki_${name} PRIVATE ${SAKI_WARNINGS})
  target_link_libraries(saki_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# saki_add_module_test(NAME SOURCES ... DEPS ...): one binary <NAME>_test per module, registered
# twice with CTest: <NAME>_unit (every suite not named *Slow*) labelled `unit`, and <NAME>_slow
# (suites named *SlowTest) labelled `slow`, so CI and the sanitizer build can pick.
function(saki_add_module_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name}_test ${ARG_SOURCES})
  target_compile_options(${name}_test PRIVATE ${SAKI_WARNINGS})
  target_link_libraries(${name}_test PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name}_test PRIVATE SAKI_ASSET_DIR="${SAKI_ASSET_DIR}")
  add_test(NAME ${name}_unit COMMAND ${name}_test --gtest_filter=-*Slow*)
  add_test(NAME ${name}_slow COMMAND ${name}_test --gtest_filter=*Slow*)
  # Each test's temporary files go to its own folder in the build tree (TMPDIR, which
  # std::filesystem::temp_directory_path reads), so that two checkouts, or a unit and a slow run
  # of one binary, testing at once do not write the same files.
  set(tmp ${PROJECT_BINARY_DIR}/test-tmp)
  set_tests_properties(${name}_unit PROPERTIES LABELS unit ENVIRONMENT TMPDIR=${tmp}/${name}_unit)
  set_tests_properties(${name}_slow PROPERTIES LABELS slow ENVIRONMENT TMPDIR=${tmp}/${name}_slow)
  add_custom_target(${name}_test_tmp ALL COMMAND ${CMAKE_COMMAND} -E make_directory
                                                 ${tmp}/${name}_unit ${tmp}/${name}_slow)
endfunction()
