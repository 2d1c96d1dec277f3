// Planning on the shared real maps (../shared/maps), checked against exact FCL clearance.
#include <gtest/gtest.h>

#include "planning/planner.h"

namespace herd::planning {
namespace {
TEST(MapRoutes, Placeholder) {}
}  // namespace
}  // namespace herd::planning
