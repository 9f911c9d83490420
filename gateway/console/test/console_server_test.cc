#include <gtest/gtest.h>
TEST(ConsoleServerPending, NotYet) { GTEST_SKIP() << "written next"; }
