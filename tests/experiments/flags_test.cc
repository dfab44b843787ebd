#include "experiments/flags.h"

#include <gtest/gtest.h>

namespace sdslam {
namespace {

TEST(FlagSet, ParsesValuesAndListsDefaultsInHelp) {
  std::string scene = "mandala";
  int frames = 300;
  double noise = 2.0;
  bool quiet = false;
  FlagSet f("prog", "summary");
  f.String("scene", &scene, "scene name");
  f.Int("frames", &frames, "frames");
  f.Double("noise", &noise, "noise");
  f.Bool("quiet", &quiet, "quiet");
  const std::string help = f.Help();
  EXPECT_NE(help.find("--scene TEXT"), std::string::npos);
  EXPECT_NE(help.find("(default: 300)"), std::string::npos);
  EXPECT_NE(help.find("(default: mandala)"), std::string::npos);
  const char* argv[] = {"prog", "--scene", "organ", "--frames=20", "--quiet", "--noise", "0.5"};
  ASSERT_TRUE(f.Parse(7, const_cast<char**>(argv), 1).ok());
  EXPECT_EQ(scene, "organ");
  EXPECT_EQ(frames, 20);
  EXPECT_TRUE(quiet);
  EXPECT_DOUBLE_EQ(noise, 0.5);
  EXPECT_TRUE(f.was_set("frames"));
}

TEST(FlagSet, RejectsUnknownOptionsAndBadNumbers) {
  int frames = 1;
  FlagSet f("prog", "summary");
  f.Int("frames", &frames, "frames");
  const char* a1[] = {"prog", "--frame", "3"};
  Status st = f.Parse(3, const_cast<char**>(a1), 1);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("unknown option --frame"), std::string::npos);
  const char* a2[] = {"prog", "--frames", "3x"};
  st = f.Parse(3, const_cast<char**>(a2), 1);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("invalid value '3x'"), std::string::npos);
  const char* a3[] = {"prog", "--frames"};
  st = f.Parse(2, const_cast<char**>(a3), 1);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("needs a value"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
