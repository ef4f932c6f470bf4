#include "datasets/session.h"

#include <gtest/gtest.h>

namespace ankletune::datasets {
namespace {

TEST(SessionTest, MarkerForRoleFollowsTheMap) {
  Session s;
  s.markers.markers.push_back({"LASIS", {}});
  s.markers.markers.push_back({"RASI", {}});
  s.meta.marker_map["LASI"] = "LASIS";
  ASSERT_NE(s.MarkerForRole("LASI"), nullptr);
  EXPECT_EQ(s.MarkerForRole("LASI")->name, "LASIS");
  ASSERT_NE(s.MarkerForRole("RASI"), nullptr);  // unmapped role: same name
  EXPECT_EQ(s.MarkerForRole("LPSI"), nullptr);
}

}  // namespace
}  // namespace ankletune::datasets
