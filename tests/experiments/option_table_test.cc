// The one options path: every field of SystemOptions written to YAML and read back is the same
// value; flags override a config; errors name the file, the key and the flag.
#include "experiments/option_table.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>

#include "experiments/command_line.h"
#include "experiments/option_fields.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

TEST(OptionTable, NumbersReadBackExactly) {
  for (double v :
       {0.1, 1.0 / 3, 2e4, 1e-300, -7.25, 0.85, 1e22, std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    double back;
    ASSERT_TRUE(ParseNumber(FormatNumber(v), &back)) << FormatNumber(v);
    EXPECT_EQ(back, v) << FormatNumber(v);
  }
  double nan;
  EXPECT_TRUE(ParseNumber(FormatNumber(std::nan("")), &nan));
  EXPECT_TRUE(std::isnan(nan));
  double d;
  EXPECT_FALSE(ParseNumber("3x", &d));
  EXPECT_FALSE(ParseNumber("", &d));
  EXPECT_FALSE(ParseNumber("1,5", &d));
}

// An infinite weight or threshold is refused where it is read, unless the field says what
// `.inf` means; the value is left as it was.
TEST(OptionTable, InfinityOnlyWhereTheFieldTakesIt) {
  OptionTable t;
  double w = 2, gate = 0.1;
  std::vector<double> rounds = {6, 4};
  Eigen::Vector3d v(1, 2, 3);
  t.Double("w", &w, "a weight");
  t.Double("gate", &gate, "a gate (.inf: none)", true);
  t.Doubles("rounds", &rounds, "thresholds");
  t.Vector<3>("v", &v, "a vector");
  Status s = t.Set("w", "inf");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "w: expected a finite number, not 'inf'");
  EXPECT_FALSE(t.Set("w", "-.inf").ok());
  EXPECT_EQ(w, 2);
  EXPECT_TRUE(t.Set("w", "3.5").ok());
  EXPECT_EQ(w, 3.5);
  EXPECT_TRUE(t.Set("gate", ".inf").ok());
  EXPECT_TRUE(std::isinf(gate));
  EXPECT_FALSE(t.Set("rounds", "6,inf").ok());
  EXPECT_EQ(rounds, (std::vector<double>{6, 4}));
  EXPECT_FALSE(t.Set("v", "1,inf,3").ok());
  EXPECT_TRUE(t.Set("v", "1,5,3").ok());
  EXPECT_EQ(v.y(), 5);
}

// Every field of SystemOptions moved off its default, through YAML text and back.
TEST(OptionTable, EveryFieldOfTheSystemRoundTripsThroughYaml) {
  SystemOptions a;
  OptionTable ta;
  AddFields(&ta, "system", &a);
  ASSERT_GE(ta.fields().size(), 116u);  // every field of every nested struct
  // A value of each field's type, different from the default.
  for (const OptionTable::Field& f : ta.fields()) {
    std::string text;
    if (f.type == "int" || f.type == "uint64")
      text = std::to_string(std::stol(f.get()) + 3);
    else if (f.type == "double")
      text = FormatNumber(std::stod(f.get() == ".inf" ? "1" : f.get()) * 1.5 + 0.125);
    else if (f.type == "bool")
      text = f.get() == "true" ? "false" : "true";
    else if (f.type == "doubles")
      text = f.path.find("camera_prior") != std::string::npos ? "1,2,3,4,5,6" : "7,3.5";
    else if (f.type.find('|') != std::string::npos)
      text = f.type.substr(f.type.rfind('|') + 1);
    else
      text = "x";
    ASSERT_TRUE(ta.Set(f.path, text).ok()) << f.path << " = " << text;
  }
  YAML::Emitter e;
  e << ta.ToYaml();
  SystemOptions b;
  OptionTable tb;
  AddFields(&tb, "system", &b);
  const Status st = tb.Read(YAML::Load(e.c_str())["system"], "test.yaml", "system");
  ASSERT_TRUE(st.ok()) << st.message();
  for (const OptionTable::Field& f : ta.fields())
    EXPECT_EQ(tb.Find(f.path)->get(), f.get()) << f.path;
  EXPECT_EQ(b.sft.camera_prior[5], 6);
  EXPECT_EQ(b.step2.refine_thresholds_px, (std::vector<double>{7, 3.5}));
  EXPECT_EQ(b.keyframes.every, a.keyframes.every);
  EXPECT_NE(b.keyframes.every, SystemOptions().keyframes.every);
}

TEST(OptionTable, ErrorsNameTheFileAndTheKey) {
  SystemOptions o;
  OptionTable t;
  AddFields(&t, "system", &o);
  Status st = t.Read(YAML::Load("system: {step1: {homography: maybe}}"), "c.yaml");
  EXPECT_NE(
      st.message().find("c.yaml: system.step1.homography: expected true or false, not 'maybe'"),
      std::string::npos)
      << st.message();
  st = t.Read(YAML::Load("system: {stepone: 3}"), "c.yaml");
  EXPECT_NE(st.message().find("c.yaml: unknown option 'system.stepone'"), std::string::npos)
      << st.message();
  st = t.Read(YAML::Load("system: {sft: {solver: fast}}"), "c.yaml");
  EXPECT_NE(st.message().find("'fast' is not one of ceres|banded"), std::string::npos)
      << st.message();
  st = t.Read(YAML::Load("system: {max_points: [1, 2]}"), "c.yaml");
  EXPECT_FALSE(st.ok());
  EXPECT_TRUE(t.Read(YAML::Load("system.max_points: 123"), "flat.yaml").ok()) << "flat keys";
  EXPECT_EQ(o.max_points, 123);
  // One option given twice: refused, and nothing of the file is taken for the repeated key
  // (yaml-cpp alone would keep the first of two equal keys and drop the second silently).
  st = t.Read(YAML::Load("system:\n  max_points: 7\n  max_points: 9\n"), "twice.yaml");
  EXPECT_NE(st.message().find("twice.yaml:3: 'max_points' given twice in one map"),
            std::string::npos)
      << st.message();
  st = t.Read(YAML::Load("system.max_points: 7\nsystem: {max_points: 9}\n"), "both.yaml");
  EXPECT_NE(st.message().find("both.yaml: system.max_points: given twice"), std::string::npos)
      << st.message();
  EXPECT_EQ(o.max_points, 7) << "the first of the two was read before the second was refused";
}

// argv from words.
struct Argv {
  explicit Argv(std::vector<std::string> w) : words(std::move(w)) {
    for (std::string& s : words) ptrs.push_back(s.data());
  }
  int argc() { return static_cast<int>(ptrs.size()); }
  char** argv() { return ptrs.data(); }
  std::vector<std::string> words;
  std::vector<char*> ptrs;
};

TEST(CommandLine, FlagsOverrideTheConfigAndChecksNameTheFlag) {
  testing::TempDir dir;
  testing::WriteAll(dir / "c.yaml",
                    "config:\n  system:\n    max_points: 250\n    loss: {min_inliers: 9}\n");
  SystemOptions o;
  std::string out;
  CommandLine cl("demo", "demo", "a test");
  AddFields(&cl.table(), "system", &o);
  cl.Flag("max-points", "system.max_points");
  cl.Flag("min-inliers", "system.loss.min_inliers");
  cl.Plain("out", &out, "folder");
  Argv a({"demo", "--config", dir / "c.yaml", "--max-points", "300", "--set",
          "system.mask_margin=2", "--out", "o"});
  ASSERT_EQ(cl.Parse(a.argc(), a.argv()), -1);
  EXPECT_EQ(o.max_points, 300) << "the flag wins";
  EXPECT_EQ(o.loss.min_inliers, 9) << "from the config";
  EXPECT_EQ(o.mask_margin, 2) << "--set";
  EXPECT_EQ(out, "o");
  EXPECT_TRUE(cl.given("max-points"));
  EXPECT_FALSE(cl.given("min-inliers"));
  o.loss.min_inliers = 2;
  std::string why;
  ASSERT_FALSE(o.Check(&why));
  EXPECT_EQ(cl.Explain(why, "system."), "loss.min_inliers must be >= 6 (--min-inliers)");
  SystemOptions p;
  CommandLine bad("demo", "demo", "a test");
  AddFields(&bad.table(), "system", &p);
  bad.Flag("max-points", "system.max_points");
  Argv b({"demo", "--max-points", "3x"});
  EXPECT_EQ(bad.Parse(b.argc(), b.argv()), 2);
  Argv c({"demo", "--set", "system.nope=1"});
  EXPECT_EQ(bad.Parse(c.argc(), c.argv()), 2);
}

// `--set` overrides a switch that sets the same field, wherever either stands on the line (the
// switch's other fields stay); a bad value is a usage error.
TEST(CommandLine, SetOverridesASwitch) {
  for (bool set_first : {false, true}) {
    SystemOptions o;
    CommandLine cl("demo", "demo", "a test");
    AddFields(&cl.table(), "system", &o);
    cl.Switch("lasting", {{"system.step1.keep_rejected", "30"}, {"system.max_points", "250"}},
              "two fields");
    std::vector<std::string> args = {"demo", "--lasting"};
    args.insert(set_first ? args.begin() + 1 : args.end(),
                {"--set", "system.step1.keep_rejected=5"});
    Argv a(args);
    ASSERT_EQ(cl.Parse(a.argc(), a.argv()), -1);
    EXPECT_EQ(o.step1.keep_rejected, 5) << "set first: " << set_first;
    EXPECT_EQ(o.max_points, 250);
  }
  SystemOptions p;
  CommandLine bad("demo", "demo", "a test");
  AddFields(&bad.table(), "system", &p);
  Argv b({"demo", "--set", "system.step1.keep_rejected=x"});
  EXPECT_EQ(bad.Parse(b.argc(), b.argv()), 2);
}

}  // namespace
}  // namespace sdslam
