// The Table 10 analogue: Wilson intervals against published values, the row counts.
#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/sim_table.hpp"

namespace probgrasp::eval {
namespace {

TEST(SimTable, WilsonIntervalMatchesTheClosedForm) {
  // Wilson (1927) for 8 of 10 at z = 1.96: [0.4902, 0.9433] (e.g. Newcombe 1998 table I method 3 style).
  const Interval i = wilsonInterval(8, 10);
  EXPECT_NEAR(i.value, 0.8, 1e-12);
  EXPECT_NEAR(i.lo, 0.4902, 1e-4);
  EXPECT_NEAR(i.hi, 0.9433, 1e-4);
  const Interval z = wilsonInterval(0, 10);
  EXPECT_NEAR(z.lo, 0.0, 1e-12);
  EXPECT_NEAR(z.hi, 0.2775, 1e-4);
}

TEST(SimTable, MeanIntervalAndRows) {
  const Interval m = meanInterval({1.0, 2.0, 3.0});
  EXPECT_NEAR(m.value, 2.0, 1e-12);
  EXPECT_NEAR(m.hi - m.value, 1.96 * 1.0 / std::sqrt(3.0), 1e-12);
  std::vector<nlohmann::json> t = {
      {{"setup", "single"},
       {"policy", "a"},
       {"outcome", "success"},
       {"st_sim_s", 2.0},
       {"distance_m", 0.1},
       {"analytic_agrees", true}},
      {{"setup", "single"}, {"policy", "a"}, {"outcome", "abort"}, {"st_sim_s", 20.0}, {"distance_m", 1.0}},
      {{"setup", "single"},
       {"policy", "b"},
       {"outcome", "failure"},
       {"st_sim_s", 4.0},
       {"distance_m", 0.3},
       {"analytic_agrees", false}}};
  const std::string md = renderSimTable(t, TableFormat::Markdown);
  EXPECT_NE(md.find("| single | a | 2 | 50 % ["), std::string::npos) << md;
  EXPECT_NE(md.find("| 2.0 ["), std::string::npos) << md;  // ST over executed trials only
  EXPECT_NE(md.find("| 1/1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| single | b | 1 | 0 % ["), std::string::npos) << md;
  EXPECT_NE(renderSimTable(t, TableFormat::Latex).find("50 \\%"), std::string::npos);
  EXPECT_THROW(renderSimTable({}, TableFormat::Csv), DataError);
  t[0]["outcome"] = "maybe";
  EXPECT_THROW(renderSimTable(t, TableFormat::Csv), DataError);
}

}  // namespace
}  // namespace probgrasp::eval
