// StarCatalog and navigation-star selection on synthetic catalogs (no files: the committed
// catalog is tested in tests/io/test_catalog_file.cpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/testing/rotation_matchers.hpp"

namespace astrodeck {
namespace {

using ::testing::ElementsAre;

CatalogStar Star(std::uint32_t hip, double ra_deg, double dec_deg, double v_mag,
                 std::uint32_t component = 0) {
  CatalogStar s;
  s.hip = hip;
  s.component = component;
  s.ra_rad = ra_deg * kDegToRad;
  s.dec_rad = dec_deg * kDegToRad;
  s.v_mag = v_mag;
  return s;
}

TEST(CatalogStar, UnitVectorFollowsRaAndDec) {
  using astrodeck::testing::DirectionNear;
  EXPECT_THAT(Star(1, 0, 0, 1).UnitVectorIcrs(), DirectionNear(Vec3(1, 0, 0), 1e-9));
  EXPECT_THAT(Star(1, 90, 0, 1).UnitVectorIcrs(), DirectionNear(Vec3(0, 1, 0), 1e-9));
  EXPECT_THAT(Star(1, 10, 90, 1).UnitVectorIcrs(), DirectionNear(Vec3(0, 0, 1), 1e-9));
  EXPECT_THAT(Star(1, 180, -45, 1).UnitVectorIcrs(),
              DirectionNear(Vec3(-1, 0, -1), 1e-9));
  EXPECT_NEAR(Star(1, 123, -33, 1).UnitVectorIcrs().norm(), 1.0, 1e-15);
}

TEST(CatalogStar, FlagBitsAreDistinctAndAllKnown) {
  const std::uint32_t flags[] = {kStarFlagComponent,      kStarFlagSharedHip,
                                 kStarFlagSecondary,      kStarFlagNoProperMotion,
                                 kStarFlagNoParallax,     kStarFlagEpochCorrected,
                                 kStarFlagMergedComponents};
  std::uint32_t all = 0;
  for (std::uint32_t f : flags) {
    EXPECT_EQ(f & (f - 1), 0u) << f;  // one bit
    EXPECT_EQ(all & f, 0u) << f;      // not used twice
    all |= f;
  }
  EXPECT_EQ(kStarFlagMergedComponents, 64u);
  EXPECT_EQ(all, kStarFlagsKnown);
  EXPECT_EQ(kStarFlagsKnown, 127u);
}

TEST(StarCatalog, FindHipReturnsTheBrightestRecordOfAHip) {
  const StarCatalog catalog({Star(10, 1, 1, 4.0), Star(20, 2, 2, 3.2, 2), Star(20, 2, 2, 1.1, 1),
                             Star(20, 2, 2, 5.0, 3), Star(30, 3, 3, 6.0)});
  ASSERT_EQ(catalog.size(), 5u);
  ASSERT_NE(catalog.FindHip(20), nullptr);
  EXPECT_EQ(catalog.FindHip(20)->component, 1u);
  EXPECT_EQ(catalog.IndexOfHip(20), 2u);
  EXPECT_EQ(catalog.FindHip(10)->v_mag, 4.0);
  EXPECT_EQ(catalog.FindHip(99), nullptr);
  EXPECT_EQ(catalog.IndexOfHip(99), catalog.size());
  std::vector<std::uint32_t> order;
  for (const CatalogStar& s : catalog) order.push_back(s.hip);
  EXPECT_THAT(order, ElementsAre(10, 20, 20, 20, 30));
  EXPECT_TRUE(StarCatalog().empty());
}

TEST(StarCatalog, EqualMagnitudesPickTheLowestComponent) {
  const StarCatalog catalog({Star(5, 0, 0, 2.0, 3), Star(5, 0, 0, 2.0, 1)});
  EXPECT_EQ(catalog.FindHip(5)->component, 1u);
}

TEST(NavigationStarParams, DefaultSeparationIsTwoPixelsAtTheA1PlateScale) {
  EXPECT_NEAR(PlateScaleRadPerPx(0.013, 94.938) * kRadToArcsec, 28.244, 0.001);
  const NavigationStarParams params = NavigationStarParamsFor(6.0, 0.013, 94.938);
  EXPECT_EQ(params.magnitude_limit, 6.0);
  EXPECT_NEAR(params.min_separation_rad * kRadToArcsec, 56.488, 0.001);
  EXPECT_NEAR(NavigationStarParams{}.min_separation_rad, params.min_separation_rad, 1e-9);
  EXPECT_NEAR(NavigationStarParamsFor(6.0, 0.013, 94.938, 3.0).min_separation_rad,
              SeparationFromPixels(3.0, PlateScaleRadPerPx(0.013, 94.938)), 1e-15);
}

TEST(SelectNavigationStars, MagnitudeLimitIsRespected) {
  const StarCatalog catalog({Star(1, 10, 0, 1.0), Star(2, 20, 0, 6.5), Star(3, 30, 0, 6.55),
                             Star(4, 40, 0, 7.4), Star(5, 50, 0, -1.4)});
  NavigationStarParams params;
  params.magnitude_limit = 6.5;
  const NavigationStarSelection nav = SelectNavigationStars(catalog, params);
  EXPECT_THAT(nav.hips, ElementsAre(1, 2, 5));
  EXPECT_THAT(nav.indices, ElementsAre(0, 1, 4));
  EXPECT_EQ(nav.dropped_magnitude, 2u);
  EXPECT_EQ(nav.dropped_blended, 0u);
  EXPECT_EQ(nav.close_pairs, 0u);
}

TEST(SelectNavigationStars, ClosePairOfSimilarBrightnessDropsBoth) {
  const double sep = 30.0 / 3600.0;  // 30" apart in declination, 56.5" limit
  const StarCatalog catalog(
      {Star(1, 100, 20, 5.0), Star(2, 100, 20 + sep, 5.5), Star(3, 150, 20, 5.0)});
  const NavigationStarSelection nav = SelectNavigationStars(catalog, NavigationStarParams{});
  EXPECT_THAT(nav.hips, ElementsAre(3));
  EXPECT_EQ(nav.dropped_blended, 2u);
  EXPECT_EQ(nav.close_pairs, 1u);
}

TEST(SelectNavigationStars, DominantStarIsKeptAndItsFaintCompanionDropped) {
  const double sep = 30.0 / 3600.0;
  // 3.0 vs 5.6: 2.6 mag > 2.5, the bright one dominates. 3.0 vs 5.4: 2.4 mag, both go.
  const StarCatalog dominant({Star(1, 100, 20, 3.0), Star(2, 100, 20 + sep, 5.6)});
  const NavigationStarSelection a = SelectNavigationStars(dominant, NavigationStarParams{});
  EXPECT_THAT(a.hips, ElementsAre(1));
  EXPECT_EQ(a.dropped_blended, 1u);
  const StarCatalog close({Star(1, 100, 20, 3.0), Star(2, 100, 20 + sep, 5.4)});
  const NavigationStarSelection b = SelectNavigationStars(close, NavigationStarParams{});
  EXPECT_TRUE(b.hips.empty());
  EXPECT_EQ(b.dropped_blended, 2u);
}

TEST(SelectNavigationStars, NeighbourFainterThanTheLimitStillBlends) {
  const double sep = 20.0 / 3600.0;
  NavigationStarParams params;
  params.magnitude_limit = 6.5;
  const StarCatalog catalog({Star(1, 200, -40, 6.0), Star(2, 200, -40 + sep, 7.2),
                             Star(3, 210, -40, 7.3), Star(4, 210, -40 + sep, 7.4)});
  const NavigationStarSelection nav = SelectNavigationStars(catalog, params);
  EXPECT_TRUE(nav.hips.empty());
  EXPECT_EQ(nav.dropped_blended, 1u);    // star 1
  EXPECT_EQ(nav.dropped_magnitude, 3u);  // 2, 3, 4
  EXPECT_EQ(nav.close_pairs, 1u);        // 3-4 has no star within the limit
}

TEST(SelectNavigationStars, ExcludedFlagsAreDroppedButStillBlend) {
  const double sep = 20.0 / 3600.0;
  CatalogStar unreliable = Star(1, 300, 10, 4.0);
  unreliable.flags = kStarFlagNoProperMotion;
  const StarCatalog catalog({unreliable, Star(2, 300, 10 + sep, 4.5), Star(3, 310, 10, 4.0)});
  const NavigationStarSelection nav = SelectNavigationStars(catalog, NavigationStarParams{});
  EXPECT_THAT(nav.hips, ElementsAre(3));
  EXPECT_EQ(nav.dropped_flags, 1u);
  EXPECT_EQ(nav.dropped_blended, 1u);
  NavigationStarParams keep_all;
  keep_all.exclude_flags = 0;
  EXPECT_THAT(SelectNavigationStars(StarCatalog({unreliable}), keep_all).hips, ElementsAre(1));
}

TEST(SelectNavigationStars, SeparationThresholdIsSharp) {
  NavigationStarParams params;
  params.min_separation_rad = 56.5 * kArcsecToRad;
  const double below = 56.0 / 3600.0;
  const double above = 57.0 / 3600.0;
  const StarCatalog catalog({Star(1, 10, 0, 5.0), Star(2, 10 + below, 0, 5.0),
                             Star(3, 50, 0, 5.0), Star(4, 50 + above, 0, 5.0)});
  const NavigationStarSelection nav = SelectNavigationStars(catalog, params);
  EXPECT_THAT(nav.hips, ElementsAre(3, 4));
}

TEST(SelectNavigationStars, FindsPairsAcrossRaZeroAndAtThePole) {
  const StarCatalog catalog({Star(1, 359.999, 0, 5.0), Star(2, 0.001, 0, 5.0),  // 7.2" apart
                             Star(3, 0, 89.9995, 5.0), Star(4, 180, 89.9995, 5.0),  // 3.6"
                             Star(5, 90, 45, 5.0)});
  const NavigationStarSelection nav = SelectNavigationStars(catalog, NavigationStarParams{});
  EXPECT_THAT(nav.hips, ElementsAre(5));
  EXPECT_EQ(nav.close_pairs, 2u);
}

// The declination sweep finds exactly the pairs that testing every pair finds.
TEST(SelectNavigationStars, SweepAgreesWithBruteForceOnADenseField) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ra(30.0, 30.5);
  std::uniform_real_distribution<double> dec(-60.3, -60.0);
  std::uniform_real_distribution<double> mag(2.0, 7.5);
  std::vector<CatalogStar> stars;
  for (std::uint32_t i = 0; i < 3000; ++i) stars.push_back(Star(i + 1, ra(rng), dec(rng), mag(rng)));
  const StarCatalog catalog(stars);
  NavigationStarParams params;
  params.magnitude_limit = 6.5;
  const NavigationStarSelection nav = SelectNavigationStars(catalog, params);

  std::vector<char> drop(stars.size(), 0);
  std::size_t pairs = 0;
  const double min_cos = std::cos(params.min_separation_rad);
  for (std::size_t a = 0; a < stars.size(); ++a) {
    for (std::size_t b = a + 1; b < stars.size(); ++b) {
      if (stars[a].UnitVectorIcrs().dot(stars[b].UnitVectorIcrs()) <= min_cos) continue;
      if (stars[a].v_mag > 6.5 && stars[b].v_mag > 6.5) continue;
      ++pairs;
      const std::size_t bright = stars[a].v_mag <= stars[b].v_mag ? a : b;
      const std::size_t faint = bright == a ? b : a;
      drop[faint] = 1;
      if (stars[faint].v_mag - stars[bright].v_mag <= params.dominance_mag) drop[bright] = 1;
    }
  }
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < stars.size(); ++i) {
    if (stars[i].v_mag <= 6.5 && !drop[i]) kept.push_back(i);
  }
  EXPECT_GT(pairs, 50u);  // the field is dense enough to exercise the rule
  EXPECT_EQ(nav.close_pairs, pairs);
  EXPECT_EQ(nav.indices, kept);
  EXPECT_EQ(nav.dropped_flags, 0u);
  EXPECT_EQ(nav.indices.size() + nav.dropped_blended + nav.dropped_magnitude, stars.size());
}

}  // namespace
}  // namespace astrodeck
