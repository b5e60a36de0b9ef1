// The TOML reader: types, ranges and unknown keys become diagnostics with file:line:column, all
// collected before anything is thrown.
#include <gtest/gtest.h>

#include "common/config.h"

namespace hogel {
namespace {

ConfigTable Parse(const std::string& text, Diagnostics* diags) {
  std::optional<ConfigTable> t = ConfigTable::ParseText(text, "test.toml", diags);
  EXPECT_TRUE(t.has_value());
  return *t;
}

TEST(Config, ReadsValuesAndDefaults) {
  Diagnostics d;
  ConfigTable t = Parse("a = 2.5\nb = 3\nc = \"x\"\nv = [1, 2]\n[sub]\nflag = true\n", &d);
  EXPECT_DOUBLE_EQ(t.Number("a", 0, 0, 10), 2.5);
  EXPECT_DOUBLE_EQ(t.Number("b", 0, 0, 10), 3.0);  // integers are numbers too
  EXPECT_EQ(t.String("c", "", {"x", "y"}), "x");
  EXPECT_EQ(t.Integers("v", {}, 2, 0, 5), (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(t.Integer("missing", 7, 0, 10), 7);
  auto sub = t.Table("sub");
  ASSERT_TRUE(sub);
  EXPECT_TRUE(sub->Bool("flag", false));
  t.ReportUnused();
  EXPECT_TRUE(d.Empty());
}

TEST(Config, ReportsEveryProblemWithItsLocation) {
  Diagnostics d;
  ConfigTable t = Parse("a = \"text\"\nb = 99\n\nc = \"z\"\n[sub]\nspelt_wrong = 1\n", &d);
  t.Number("a", 0, 0, 10);
  t.Integer("b", 0, 0, 10);
  t.String("c", "", {"x", "y"});
  t.Table("sub");
  t.ReportUnused();
  ASSERT_EQ(d.Items().size(), 4u);
  const auto& items = d.Items();
  EXPECT_EQ(items[0].line, 1);
  EXPECT_NE(items[0].message.find("'a' is a string"), std::string::npos) << items[0].message;
  EXPECT_EQ(items[1].line, 2);
  EXPECT_NE(items[1].message.find("[0, 10]"), std::string::npos) << items[1].message;
  EXPECT_EQ(items[2].line, 4);
  EXPECT_NE(items[2].message.find("\"x\", \"y\""), std::string::npos) << items[2].message;
  EXPECT_EQ(items[3].line, 6);
  EXPECT_NE(items[3].message.find("unknown key 'sub.spelt_wrong'"), std::string::npos);
  EXPECT_EQ(items[3].Format().rfind("test.toml:6:1: ", 0), 0u) << items[3].Format();
  EXPECT_THROW(d.ThrowIfAny(), InputError);
}

TEST(Config, SyntaxErrorHasLineAndColumn) {
  Diagnostics d;
  EXPECT_FALSE(ConfigTable::ParseText("a = 1\nb = = 2\n", "bad.toml", &d));
  ASSERT_EQ(d.Items().size(), 1u);
  EXPECT_EQ(d.Items()[0].file, "bad.toml");
  EXPECT_EQ(d.Items()[0].line, 2);
  EXPECT_NE(d.Items()[0].message.find("not valid TOML"), std::string::npos);
}

TEST(Config, OpenRangeAndNonFinite) {
  Diagnostics d;
  ConfigTable t = Parse("fov = 180.0\nx = nan\n", &d);
  EXPECT_DOUBLE_EQ(t.NumberOpen("fov", 90, 0, 180), 90);
  EXPECT_DOUBLE_EQ(t.Number("x", 1, -10, 10), 1);
  ASSERT_EQ(d.Items().size(), 2u);
  EXPECT_NE(d.Items()[0].message.find("bounds excluded"), std::string::npos);
}

TEST(Config, MissingFile) {
  Diagnostics d;
  EXPECT_FALSE(ConfigTable::ParseFile("/nonexistent/x.toml", &d));
  ASSERT_EQ(d.Items().size(), 1u);
  EXPECT_NE(d.Items()[0].Format().find("/nonexistent/x.toml"), std::string::npos);
}

TEST(Config, NonAsciiOnlyWhereTomlAllowsIt) {
  // In strings, quoted keys and comments: fine.
  Diagnostics ok;
  std::optional<ConfigTable> t = ConfigTable::ParseText(
      "# caf\xc3\xa9\n\"cl\xc3\xa9\" = \"\xc3\xa9t\xc3\xa9\"\nx = \"\"\"a\\\n  b\"\"\"\n",
      "ok.toml", &ok);
  ASSERT_TRUE(t) << (ok.Empty() ? "" : ok.Items()[0].message);
  EXPECT_EQ(t->String("x", ""), "ab");
  // Code points toml++ 3.3 cannot test for whitespace reach it shielded and come back unchanged.
  Diagnostics kept;
  std::optional<ConfigTable> u = ConfigTable::ParseText(
      "y = \"caf\xc3\xa9 \xe3\x80\x81 \xef\xac\x90 \xd1\x80\"\n", "u.toml", &kept);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->String("y", ""), "caf\xc3\xa9 \xe3\x80\x81 \xef\xac\x90 \xd1\x80");
  // In invalid text toml++ scans for a token's end anywhere: still a plain error.
  Diagnostics bad_value;
  EXPECT_FALSE(ConfigTable::ParseText("mesh = +\"\xd1\x80sr\"\n", "v.toml", &bad_value));
  ASSERT_EQ(bad_value.Items().size(), 1u);
  EXPECT_NE(bad_value.Items()[0].message.find("not valid TOML"), std::string::npos);
  // Where TOML allows none (a bare key, after a line-ending backslash): refused before toml++,
  // whose whitespace test has undefined behaviour on such characters, ever sees them.
  for (const std::string bad : {"rotate_deg \xc3\xa3g = 1\n", "x = \"\"\"a\\\n\xc3\xa3\"\"\"\n",
                                "x = \"\"\"a\\\xef\xbb\xbe\"\"\"\n"}) {
    Diagnostics d;
    EXPECT_FALSE(ConfigTable::ParseText(bad, "bad.toml", &d)) << bad;
    ASSERT_EQ(d.Items().size(), 1u);
    EXPECT_NE(d.Items()[0].message.find("non-ASCII"), std::string::npos) << d.Items()[0].message;
  }
}

}  // namespace
}  // namespace hogel
