#include "execution/executive.h"

#include <gtest/gtest.h>

namespace saki::execution {
namespace {

TEST(ExecutiveTest, Placeholder) {}

}  // namespace
}  // namespace saki::execution
