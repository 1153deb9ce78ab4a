// The grasp-and-place sequence of grasp_place_test.cpp on the dual arm of
// scenes/ch4-1.yaml (no walls): the right hand picks the cube from its
// table and puts it into the left table's goal region (where it reaches
// across), both arms starting anywhere within their limits, collision free.
// FOLIATE_TEST_COUNT (default 20: 10 runs here) and FOLIATE_TEST_SEED.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "grasp_place_support.hpp"

namespace foliate {
namespace {

using namespace foliate::testing;

// Measured over 50 runs (docs/controllers.md): 92 %.
constexpr double kDualArmFloor = 0.7;

TEST(GraspPlace, DualArmSequenceFromRandomStarts) {
  // scenes/ch4-1.yaml (no walls): the right hand picks the cube from its
  // table and puts it into the left table's goal region (where it reaches
  // across), both arms starting anywhere.
  const Tally tally = run_sequences({"ch4-1.yaml", "ch4-1", 0, 1, 1, "cube@right_table/bottom",
                                     "cube@right_hand/top", "cube@left_table/bottom"},
                                    testing::test_count(20) / 2, testing::test_seed(3));
  EXPECT_GE(tally.reached, kDualArmFloor * tally.runs);
}

}  // namespace
}  // namespace foliate
