#include "pivot/estimation/residuals.h"
#include <gtest/gtest.h>
TEST(EstimationResiduals, Placeholder) {}
