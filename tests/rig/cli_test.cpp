#include <gtest/gtest.h>

#include <cstdio>
#include <string>

TEST(RigCli, PrintsItsVersion) {
  FILE* p = popen((std::string(RIG_BINARY) + " version").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[128] = {};
  ASSERT_NE(fgets(buf, sizeof buf, p), nullptr);
  EXPECT_EQ(pclose(p), 0);
  EXPECT_EQ(std::string(buf).rfind("rig ", 0), 0u);
}
