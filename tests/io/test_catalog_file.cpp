// The catalog file: the committed data/hipparcos_nav_v75.csv against independent Hipparcos
// values, and the loader's handling of bad input (every error names file, line, column).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/io/catalog_file.hpp"

namespace astrodeck::io {
namespace {

using ::testing::HasSubstr;

constexpr const char* kCommittedCatalog = "data/hipparcos_nav_v75.csv";
constexpr double kMasToRad = kArcsecToRad / 1000.0;
constexpr double kHipparcosToJ2000Years = 2000.0 - 1991.25;

const StarCatalog& Committed() {
  static const Loaded<StarCatalog> loaded = LoadCatalog(kCommittedCatalog);
  EXPECT_TRUE(loaded.ok()) << loaded.ErrorText();
  return loaded.value;
}

// A reference star at the Hipparcos epoch J1991.25: ICRS RA/Dec in degrees and the proper
// motion of the same source in mas/yr (mu_alpha* = mu_alpha cos dec).
struct Reference {
  std::uint32_t hip;
  const char* name;
  double ra_deg;
  double dec_deg;
  double pm_ra_cosdec;
  double pm_dec;
};

Vec3 UnitFromRaDecDeg(double ra_deg, double dec_deg) {
  CatalogStar s;
  s.ra_rad = ra_deg * kDegToRad;
  s.dec_rad = dec_deg * kDegToRad;
  return s.UnitVectorIcrs();
}

// Linear propagation in RA and Dec over `years` (8.75 yr to J2000: second-order terms and
// perspective acceleration stay below 1 mas for these stars).
Vec3 Propagate(const Reference& r, double years) {
  const double dec = r.dec_deg + r.pm_dec * years / 3.6e6;
  const double ra = r.ra_deg + r.pm_ra_cosdec * years / 3.6e6 / std::cos(r.dec_deg * kDegToRad);
  return UnitFromRaDecDeg(ra, dec);
}

double AngleMas(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kMasToRad;
}

// Angle between the catalog's (primary) record of `r.hip` and the reference at `years` after
// J1991.25; fails the test when the star is absent.
double ResidualMas(const Reference& r, double years) {
  const CatalogStar* star = Committed().FindHip(r.hip);
  EXPECT_NE(star, nullptr) << "HIP " << r.hip << " (" << r.name << ") missing";
  if (star == nullptr) return 1e12;
  return AngleMas(star->UnitVectorIcrs(), Propagate(r, years));
}

// ESA (1997) Hipparcos Catalogue, I/239 hip_main: fields H8/H9 (RAdeg, DEdeg at J1991.25,
// ICRS) and H12/H13 (pmRA*, pmDE). Transcribed from public copies of hip_main rows and
// cross-checked: Sirius against its Tycho-2 supplement-1 record (the Hipparcos position),
// Polaris against the hip_main line quoted in Skyfield's tests, Vega against the van
// Leeuwen (2007) value (0.5 mas apart at J1991.25).
// Stellarium's positions for these stars are the Hipparcos ones carried to J2000.0.
const std::vector<Reference> kHipparcosBright = {
    {32349, "Sirius", 101.28854105, -16.71314306, -546.01, -1223.08},
    {91262, "Vega", 279.23410832, 38.78299311, 201.02, 287.46},
    {30438, "Canopus", 95.98787763, -52.69571799, 19.99, 23.67},
    {27989, "Betelgeuse", 88.79287161, 7.40703634, 27.33, 10.86},
    {24436, "Rigel", 78.63446353, -8.20163919, 1.87, -0.56},
    {24608, "Capella", 79.17206517, 45.99902927, 75.52, -427.13},
    {37279, "Procyon", 114.82724194, 5.22750767, -716.57, -1034.58},
    {97649, "Altair", 297.6945086, 8.86738491, 536.82, 385.54},
    {7588, "Achernar", 24.42813204, -57.23666007, 88.02, -40.08},
    {21421, "Aldebaran", 68.98000195, 16.50976164, 62.78, -189.36},
    {65474, "Spica", 201.2983523, -11.16124491, -42.5, -31.73},
    {80763, "Antares", 247.35194804, -26.43194608, -10.16, -23.21},
    {49669, "Regulus", 152.09358075, 11.96719513, -249.4, 4.91},
    {113368, "Fomalhaut", 344.41177323, -29.62183701, 329.22, -164.22},
    {37826, "Pollux", 116.33068263, 28.02631031, -625.69, -45.95},
    {57632, "Denebola", 177.26615977, 14.57233687, -499.02, -113.78},
    {85927, "Shaula", 263.40219373, -37.10374835, -8.9, -29.95},
    {14576, "Algol", 47.04220716, 40.9556512, 2.39, -1.44},
    {27366, "Meissa", 86.93911641, -9.66960186, 1.55, -1.2},
    {72622, "Zubenelgenubi", 222.71990536, -16.04161047, -105.69, -69.0},
    {89931, "Kaus Media", 275.24842337, -29.82803914, 29.96, -26.38},
    {90496, "Nunki", 276.99278955, -25.42124732, -44.81, -186.29},
};

// Counted once with Python directly on the three binary files of stellarium-data 0.22.2-1 (no
// project code involved): the records with HIP != 0 and V <= 7.5, their HIP numbers, and the
// HIP numbers with several such records and the records those have:
//   python3 -c "import struct,collections;c=collections.Counter()
//   for L in (0,1,2):
//    d=open(f'/usr/share/stellarium/stars/default/stars_{L}_0v0_8.cat','rb').read()
//    h=struct.unpack('<8i',d[:32]);o=32+4*20*4**L
//    for i in range(o,len(d),28):
//     if d[i:i+3]!=b'\0\0\0' and h[5]+d[i+13]*h[6]//h[7]<=7500: c[d[i:i+3]]+=1
//   g=[n for n in c.values() if n>1]
//   print(sum(c.values()),len(c),len(g),sum(g))"
// printed 26913 26381 529 1061. (Per file: 4955 in stars_0, V -1.45 .. 5.95; 20473 in stars_1,
// V 6.00 .. 7.45; 1485 in stars_2, whose range starts at V 7.50: the V = 7.50 stars.)
constexpr std::size_t kSourceRecords = 26913;
constexpr std::size_t kSourceHips = 26381;
constexpr std::size_t kSourceSharedHips = 529;
constexpr std::size_t kSourceSharedHipRecords = 1061;

// The "merged components" line of the file's header comment: "# merged components (flag 64):
// G HIP numbers whose R records all lie within ..." gives G and R.
struct MergeHeader {
  std::size_t merged_hips = 0;
  std::size_t merged_records = 0;
  std::size_t stated_source_records = 0;  // "#   = N source records with V <= 7.50 minus M"
  std::size_t stated_merged_away = 0;
};
MergeHeader ReadMergeHeader() {
  std::ifstream in(kCommittedCatalog);
  MergeHeader h;
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
    unsigned long a = 0, b = 0;
    if (std::sscanf(line.c_str(), "# merged components (flag 64): %lu HIP numbers whose %lu", &a,
                    &b) == 2) {
      h.merged_hips = a;
      h.merged_records = b;
    } else if (std::sscanf(line.c_str(), "#   = %lu source records with V <= 7.50 minus %lu", &a,
                           &b) == 2) {
      h.stated_source_records = a;
      h.stated_merged_away = b;
    }
  }
  return h;
}

// Merging removes records, never HIP numbers: the catalog holds the independently counted
// source records minus those merged into another record (R records of G merged HIP numbers
// became G records), and the HIP numbers still with several records are the others.
TEST(CommittedCatalog, LoadsWithoutErrorsAndHoldsTheSourceRecordsMinusTheMergedOnes) {
  const auto loaded = LoadCatalog(kCommittedCatalog);
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  const MergeHeader header = ReadMergeHeader();
  ASSERT_GT(header.merged_hips, 0u) << "no \"merged components\" line in the header";
  ASSERT_GE(header.merged_records, 2 * header.merged_hips);
  const std::size_t merged_away = header.merged_records - header.merged_hips;
  EXPECT_EQ(header.stated_source_records, kSourceRecords);
  EXPECT_EQ(header.stated_merged_away, merged_away);
  EXPECT_EQ(loaded.value.size(), kSourceRecords - merged_away);

  std::map<std::uint32_t, std::size_t> per_hip;
  std::size_t merged = 0;
  for (const CatalogStar& s : loaded.value) {
    ++per_hip[s.hip];
    if (s.Has(kStarFlagMergedComponents)) ++merged;
  }
  EXPECT_EQ(merged, header.merged_hips);
  EXPECT_EQ(per_hip.size(), kSourceHips);
  std::size_t shared = 0, shared_records = 0;
  for (const auto& [hip, n] : per_hip) {
    if (n < 2) continue;
    ++shared;
    shared_records += n;
  }
  EXPECT_EQ(shared, kSourceSharedHips - header.merged_hips);
  EXPECT_EQ(shared_records, kSourceSharedHipRecords - header.merged_records);
  // Measured with the committed file (merge radius 2"): 408 pairs merged, 121 HIP numbers keep
  // several records.
  EXPECT_EQ(header.merged_hips, 408u);
  EXPECT_EQ(merged_away, 408u);
  std::printf("%zu records = %zu source records - %zu merged away (%zu HIP numbers, %zu records)\n",
              loaded.value.size(), kSourceRecords, merged_away, header.merged_hips,
              header.merged_records);
}

TEST(CommittedCatalog, WellKnownStarsMatchHipparcosAtJ2000) {
  double worst_mas = 0.0;
  std::string worst;
  for (const Reference& r : kHipparcosBright) {
    const double residual = ResidualMas(r, kHipparcosToJ2000Years);
    EXPECT_LE(residual, 10.0) << r.name << " (HIP " << r.hip << ") is " << residual
                              << " mas from the Hipparcos position carried to J2000";
    // Sanity of the epoch: at J1991.25 the fast movers are far off.
    if (std::hypot(r.pm_ra_cosdec, r.pm_dec) > 100.0) {
      EXPECT_GT(ResidualMas(r, 0.0), 500.0) << r.name << ": catalog looks like epoch J1991.25";
    }
    if (residual > worst_mas) {
      worst_mas = residual;
      worst = r.name;
    }
  }
  RecordProperty("worst_residual_mas", std::to_string(worst_mas) + " (" + worst + ")");
  std::printf("worst residual of %zu bright stars: %.2f mas (%s)\n", kHipparcosBright.size(),
              worst_mas, worst.c_str());
}

// The project's requirement: these five within 0.01" of Hipparcos at J2000. Arcturus is one
// record now, the photocentre of the two components of Hipparcos' (unconfirmed) double
// solution that Stellarium keeps: 1.4 mas from the hip_main position (the bright component
// alone, the record before the merge, was 10.2 mas off). See the test below.
TEST(CommittedCatalog, RequiredStarsMatchHipparcosToTenMilliarcseconds) {
  const std::vector<Reference> required = {
      {32349, "Sirius", 101.28854105, -16.71314306, -546.01, -1223.08},
      {91262, "Vega", 279.23410832, 38.78299311, 201.02, 287.46},
      {11767, "Polaris", 37.94614689, 89.26413805, 44.22, -11.74},
      {69673, "Arcturus", 213.91811403, 19.18726997, -1093.45, -1999.4},
      {30438, "Canopus", 95.98787763, -52.69571799, 19.99, 23.67},
  };
  for (const Reference& r : required) {
    const double residual = ResidualMas(r, kHipparcosToJ2000Years);
    EXPECT_LE(residual, 10.0) << r.name << " (HIP " << r.hip << ")";
    std::printf("%-8s HIP %6u: %5.1f mas from Hipparcos at J2000\n", r.name, r.hip, residual);
  }
}

// Merged components (docs/catalog.md, "Merged components"): a record with
// kStarFlagMergedComponents is the flux-weighted photocentre of the source records it replaced,
// with their combined magnitude. The source records are the rows of these HIP numbers in the
// catalog before the merge (data/hipparcos_nav_v75.csv as of git commit 30e3d8d, built from
// stellarium-data 0.22.2-1; none of them epoch-corrected): hip, component, ra_deg, dec_deg,
// v_mag, b_v.
//
// Against Hipparcos: the hip_main J2000 positions in PyEphem (Debian python3-ephem 4.1.4,
// ephem/stars.py: Arcturus 14.26102001 h +19.18241038, Mintaka 5.53344464 h -0.29909204,
// Dubhe 11.06213019 h +61.75103324, Hadar 14.06372347 h -60.37303932 deg). For Arcturus and
// Mintaka hip_main is the photocentre of the components: the merged record is within 2 mas of
// it (before: 9.9 and 60.5 mas, the bright component). For Dubhe and Hadar hip_main is the
// bright component itself (0.9, 1.1 mas before): the merged record now lies the photocentre
// shift (49, 37 mas) from it. That is where the sensor sees the unresolved pair, 0.002 px.
TEST(CommittedCatalog, MergedRecordsAreThePhotocentreAndCombinedMagnitudeOfTheirComponents) {
  struct Component {
    std::uint32_t hip, component;
    double ra_deg, dec_deg, v_mag, b_v;
  };
  const std::vector<Component> components = {
      {69673, 1, 213.9153009977, 19.1824130007, 0.15, 0.823},
      {69673, 2, 213.9152780036, 19.1823459987, 3.45, 0.004},
      {25930, 1, 83.0016590060, -0.2990790003, 2.40, -0.028},
      {25930, 4, 83.0017069984, -0.2991359955, 3.75, 0.004},
      {54061, 1, 165.9319529941, 61.7510329944, 2.00, 0.602},
      {54061, 2, 165.9316619953, 61.7508729942, 4.90, 0.004},
      {68702, 1, 210.9558520022, -60.3730390019, 0.55, -0.028},
      {68702, 2, 210.9554579951, -60.3731830090, 3.95, 0.004},
  };
  struct HipMain {
    std::uint32_t hip;
    const char* name;
    double ra_hours, dec_deg;
    bool is_bright_component;  // hip_main gives the bright component, not the photocentre
  };
  const std::vector<HipMain> hip_main = {{69673, "Arcturus", 14.26102001, 19.18241038, false},
                                         {25930, "Mintaka", 5.53344464, -0.29909204, false},
                                         {54061, "Dubhe", 11.06213019, 61.75103324, true},
                                         {68702, "Hadar", 14.06372347, -60.37303932, true}};
  for (const HipMain& ref : hip_main) {
    Vec3 sum = Vec3::Zero();
    double flux = 0.0;
    const Component* bright = nullptr;
    std::uint32_t lowest = 1000;
    for (const Component& c : components) {
      if (c.hip != ref.hip) continue;
      const double f = std::pow(10.0, -0.4 * c.v_mag);
      sum += f * UnitFromRaDecDeg(c.ra_deg, c.dec_deg);
      flux += f;
      if (bright == nullptr || c.v_mag < bright->v_mag) bright = &c;
      lowest = std::min(lowest, c.component);
    }
    ASSERT_NE(bright, nullptr);
    const Vec3 photocentre = sum.normalized();
    const CatalogStar* star = Committed().FindHip(ref.hip);
    ASSERT_NE(star, nullptr) << ref.name;
    EXPECT_TRUE(star->Has(kStarFlagMergedComponents)) << ref.name;
    EXPECT_FALSE(star->Has(kStarFlagSecondary)) << ref.name;
    EXPECT_FALSE(star->Has(kStarFlagSharedHip)) << ref.name << ": no other source record";
    EXPECT_EQ(star->component, lowest) << ref.name;
    EXPECT_NEAR(star->v_mag, -2.5 * std::log10(flux), 0.005) << ref.name;  // 0.01 mag steps
    EXPECT_EQ(star->b_v, bright->b_v) << ref.name << ": the brightest's B-V";
    std::size_t records = 0;
    for (const CatalogStar& s : Committed()) records += s.hip == ref.hip ? 1 : 0;
    EXPECT_EQ(records, 1u) << ref.name;
    // The file keeps 1e-10 deg; the photocentre of the rows above is exact to ~1 uas.
    EXPECT_LT(AngleMas(star->UnitVectorIcrs(), photocentre), 0.01) << ref.name;

    const Vec3 hipparcos = UnitFromRaDecDeg(ref.ra_hours * 15.0, ref.dec_deg);
    const Vec3 bright_unit = UnitFromRaDecDeg(bright->ra_deg, bright->dec_deg);
    const double shift = AngleMas(bright_unit, photocentre);
    const double before = AngleMas(bright_unit, hipparcos);
    const double after = AngleMas(star->UnitVectorIcrs(), hipparcos);
    if (ref.is_bright_component) {
      EXPECT_LE(before, 2.0) << ref.name;
      EXPECT_NEAR(after, shift, 2.0) << ref.name;
    } else {
      EXPECT_LE(after, 2.0) << ref.name;
      EXPECT_NEAR(before, shift, 2.0) << ref.name;
    }
    std::printf(
        "%-8s HIP %6u: V %.2f, %4.1f mas from hip_main (bright component: %4.1f mas; "
        "photocentre shift %4.1f mas)\n",
        ref.name, ref.hip, star->v_mag, after, before, shift);
  }
}

// The "epoch-corrected" block of the file's header comment: "hip:component" items after the
// line that says "(flag 32; the records, as hip:component, follow)".
std::set<std::pair<std::uint32_t, std::uint32_t>> EpochCorrectedRecords(std::size_t* declared) {
  std::ifstream in(kCommittedCatalog);
  std::set<std::pair<std::uint32_t, std::uint32_t>> records;
  std::string line;
  bool in_list = false;
  *declared = 0;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
    if (line.rfind("# epoch-corrected: ", 0) == 0) {
      *declared = std::stoul(line.substr(19));
    } else if (line.find("the records, as hip:component, follow") != std::string::npos) {
      in_list = true;
    } else if (in_list) {
      std::istringstream items(line.substr(1));
      std::string item;
      while (items >> item) {
        const auto colon = item.find(':');
        EXPECT_NE(colon, std::string::npos) << item;
        if (colon == std::string::npos) continue;
        const bool inserted =
            records
                .insert({static_cast<std::uint32_t>(std::stoul(item.substr(0, colon))),
                         static_cast<std::uint32_t>(std::stoul(item.substr(colon + 1)))})
                .second;
        EXPECT_TRUE(inserted) << "listed twice: " << item;
      }
    }
  }
  return records;
}

// Stellarium 0.22.2 stores some positions at epoch ~J1991.25 .. J1992 (the Hipparcos/Tycho
// observation epoch) although the files say J2000.0: these nine were found by hand against
// Hipparcos, 0.08" to 2.1" off at J2000. astrodeck-make-catalog now finds such stars with
// KStars' J2000 catalog and replaces their positions (docs/catalog.md, "Epoch check"). The
// replacement is a KStars binary position, Hipparcos J1991.25 rounded to 1e-6 h and 1e-5 deg,
// carried to J2000 with the catalog's (hip_pm.dat) motion: it is good to the rounding
// (<= 27 mas x cos Dec, 18 mas) plus the difference between that motion and the reference's
// over 8.75 yr, not to 0.01" (Polaris, near the pole, is: 6.7 mas).
TEST(CommittedCatalog, PreviouslyStaleStarsAreCorrectedToJ2000) {
  const std::vector<Reference> previously_stale = {
      {11767, "Polaris", 37.94614689, 89.26413805, 44.22, -11.74},
      {1067, "Algenib", 3.30895828, 15.18361593, 4.7, -8.24},
      {8903, "Sheratan", 28.65978771, 20.80829949, 96.32, -108.8},
      {17702, "Alcyone", 56.87110065, 24.10524193, 19.35, -43.11},
      {54872, "Zosma", 168.52671705, 20.52403384, 143.31, -130.43},
      {60965, "Algorab", 187.4665965, -16.51509397, -209.97, -139.3},
      {112961, "Lambda Aqr", 343.15360192, -7.57967878, 19.51, 32.71},
      {113963, "Markab", 346.1900702, 15.20536786, 61.1, -42.56},
      // van Leeuwen (2007), I/311 hip2: RArad 0.1767427477, DErad 0.9867639420.
      {3179, "Schedar", 0.1767427477 * kRadToDeg, 0.9867639420 * kRadToDeg, 50.88, -32.13},
  };
  std::size_t declared = 0;
  const auto corrected = EpochCorrectedRecords(&declared);
  double worst = 0.0;
  std::string worst_name;
  for (const Reference& r : previously_stale) {
    const CatalogStar* star = Committed().FindHip(r.hip);
    ASSERT_NE(star, nullptr) << r.name;
    EXPECT_EQ(corrected.count({r.hip, star->component}), 1u) << r.name << " not listed";
    const double cos_dec = std::cos(r.dec_deg * kDegToRad);
    const double pm_difference_mas = std::hypot(star->pm_ra_cosdec_mas_per_yr - r.pm_ra_cosdec,
                                                star->pm_dec_mas_per_yr - r.pm_dec) *
                                     kHipparcosToJ2000Years;
    const double bound = std::hypot(27.0 * cos_dec, 18.0) + pm_difference_mas + 2.0;
    const double at_j2000 = ResidualMas(r, kHipparcosToJ2000Years);
    const double motion_mas = std::hypot(r.pm_ra_cosdec, r.pm_dec) * kHipparcosToJ2000Years;
    EXPECT_LE(at_j2000, bound) << r.name << " (HIP " << r.hip << ")";
    // It really moved off the old epoch (J1991.25 is |motion| x 8.75 yr away).
    EXPECT_GT(ResidualMas(r, 0.0), 0.75 * motion_mas) << r.name;
    std::printf(
        "%-11s HIP %6u: %5.1f mas from Hipparcos at J2000 (bound %4.1f: rounding + "
        "%4.1f mas of motion difference)\n",
        r.name, r.hip, at_j2000, bound, pm_difference_mas);
    if (at_j2000 > worst) {
      worst = at_j2000;
      worst_name = r.name;
    }
  }
  EXPECT_LE(ResidualMas(previously_stale[0], kHipparcosToJ2000Years), 10.0) << "Polaris";
  std::printf("worst of the nine: %.1f mas (%s)\n", worst, worst_name.c_str());
}

// A second, wider check of the corrected stars: PyEphem's bright-star list (Debian
// python3-ephem 4.1.4, ephem/stars.py: ESA 1997 hip_main positions carried to J2000.0 by
// Skyfield, RA in hours and Dec in degrees to 1e-8, motions mas/yr). These are the 22 of its
// 115 stars that the epoch check corrected (transcribed from that file; the package is not
// needed). Before the correction they were 84 mas (Algenib) to 4.6" (Caph) off. Bound per
// star: the KStars rounding, the catalog-vs-reference motion difference over 8.75 yr, 5 mas.
TEST(CommittedCatalog, CorrectedStarsAgreeWithPyEphemHipparcosJ2000) {
  struct AtJ2000 {
    std::uint32_t hip;
    const char* name;
    double ra_hours, dec_deg, pm_ra_cosdec, pm_dec;
  };
  const std::vector<AtJ2000> stars = {
      {13847, "Acamar", 2.97102074, -40.30467239, -53.53, 25.71},
      {17702, "Alcyone", 3.79141014, 24.10513714, 19.35, -43.11},
      {105199, "Alderamin", 21.30965876, 62.58557256, 149.91, 48.27},
      {106032, "Alfirk", 21.47766587, 70.56071602, 12.6, 8.73},
      {1067, "Algenib", 0.22059801, 15.18359590, 4.7, -8.24},
      {9640, "Almach", 2.06498696, 42.32972472, 43.08, -50.85},
      {746, "Caph", 0.15296808, 59.14977950, 523.39, -180.42},
      {3419, "Diphda", 0.72649196, -17.98660457, 232.79, 32.71},
      {17499, "Electra", 3.74792703, 24.11333922, 21.55, -44.92},
      {87833, "Eltanin", 17.94343608, 51.48889500, -8.52, -23.05},
      {107315, "Enif", 21.73643281, 9.87501126, 30.02, 1.38},
      {59803, "Gienah Corvi", 12.26343617, -17.54192948, -159.58, 22.31},
      {9884, "Hamal", 2.11955753, 23.46242310, 190.73, -145.77},
      {72607, "Kochab", 14.84509068, 74.15550496, -32.29, 11.91},
      {113963, "Markab", 23.07934827, 15.20526441, 61.1, -42.56},
      {59774, "Megrez", 12.25710003, 57.03261698, 103.56, 7.81},
      {59316, "Minkar", 12.16874463, -22.61976647, -71.52, 10.55},
      {25606, "Nihal", 5.47075644, -20.75944096, -5.03, -85.92},
      {11767, "Polaris", 2.53030100, 89.26410949, 44.22, -11.74},
      {3179, "Schedar", 0.67512237, 56.53733107, 50.36, -32.17},
      {68756, "Thuban", 14.07315271, 64.37585053, -56.52, 17.19},
      {77070, "Unukalhai", 15.73779857, 6.42562701, 134.66, 44.14},
  };
  std::size_t declared = 0;
  const auto corrected = EpochCorrectedRecords(&declared);
  double sum2 = 0.0;
  for (const AtJ2000& r : stars) {
    const CatalogStar* star = Committed().FindHip(r.hip);
    ASSERT_NE(star, nullptr) << r.name;
    EXPECT_EQ(corrected.count({r.hip, star->component}), 1u) << r.name << " not listed";
    const double residual =
        AngleMas(star->UnitVectorIcrs(), UnitFromRaDecDeg(r.ra_hours * 15.0, r.dec_deg));
    const double bound = std::hypot(27.0 * std::cos(r.dec_deg * kDegToRad), 18.0) +
                         std::hypot(star->pm_ra_cosdec_mas_per_yr - r.pm_ra_cosdec,
                                    star->pm_dec_mas_per_yr - r.pm_dec) *
                             kHipparcosToJ2000Years +
                         5.0;
    EXPECT_LE(residual, bound) << r.name << " (HIP " << r.hip << ")";
    sum2 += residual * residual;
  }
  std::printf("%zu corrected bright stars vs PyEphem (hip_main at J2000): rms %.1f mas\n",
              stars.size(), std::sqrt(sum2 / static_cast<double>(stars.size())));
  // Sabik (eta Oph, HIP 84012), a close binary, was corrected too (1.02" -> 0.16" from
  // PyEphem's 17.17296871 h, -15.72491023 deg): its component 1, and Stellarium and KStars both
  // place that component 0.15" from the Hipparcos (hip_main) position of the pair. Its
  // component 2 (V 5.65, not testable) was carried with it and the two merged (0.78" from their
  // photocentre): the record is their photocentre, 41 mas from component 1 and 197 mas from
  // hip_main (docs/catalog.md, "Merged components").
  const CatalogStar* sabik = Committed().FindHip(84012);
  ASSERT_NE(sabik, nullptr);
  EXPECT_EQ(corrected.count({84012u, sabik->component}), 1u);
  EXPECT_TRUE(sabik->Has(kStarFlagMergedComponents));
  EXPECT_LE(AngleMas(sabik->UnitVectorIcrs(), UnitFromRaDecDeg(17.17296871 * 15.0, -15.72491023)),
            210.0);
}

TEST(CommittedCatalog, EpochCorrectedRecordsAreListedInTheHeader) {
  std::size_t declared = 0;
  const auto corrected = EpochCorrectedRecords(&declared);
  EXPECT_EQ(declared, 331u);
  EXPECT_EQ(corrected.size(), declared);
  // Per V bin (lo, hi], as in docs/catalog.md.
  const std::vector<double> edges = {2, 3, 4, 5, 6, 7, 7.5};
  std::vector<std::size_t> per_bin(edges.size(), 0);
  const StarCatalog& catalog = Committed();
  std::map<std::pair<std::uint32_t, std::uint32_t>, const CatalogStar*> by_record;
  for (const CatalogStar& s : catalog) by_record[{s.hip, s.component}] = &s;
  for (const auto& [hip, component] : corrected) {
    const auto it = by_record.find({hip, component});
    ASSERT_TRUE(it != by_record.end())
        << hip << ":" << component << " listed but not in the catalog";
    const CatalogStar* found = it->second;
    std::size_t bin = 0;
    while (bin + 1 < edges.size() && found->v_mag > edges[bin] + 1e-9) ++bin;
    ++per_bin[bin];
  }
  // The epoch check corrected 331 source records, per V bin 3, 51, 69, 77, 52, 44, 35. Each
  // is one record here; 34 of them are merged records, brighter than their corrected
  // component, so they count in the bin of the combined magnitude.
  EXPECT_EQ(per_bin, (std::vector<std::size_t>{3, 54, 68, 76, 57, 46, 27}));
  // The flag marks exactly the listed records.
  std::size_t flagged = 0;
  for (const CatalogStar& s : catalog) {
    if (!s.Has(kStarFlagEpochCorrected)) continue;
    ++flagged;
    EXPECT_EQ(corrected.count({s.hip, s.component}), 1u) << s.hip << ":" << s.component << " flagged, not listed";
  }
  EXPECT_EQ(flagged, corrected.size());
  // None of the 22 bright reference stars (all right at J2000) was touched.
  for (const Reference& r : kHipparcosBright) {
    const CatalogStar* star = catalog.FindHip(r.hip);
    ASSERT_NE(star, nullptr);
    EXPECT_EQ(corrected.count({r.hip, star->component}), 0u) << r.name;
  }
}

// Fainter stars: van Leeuwen (2007) "Hipparcos, the new reduction", VizieR I/311 hip2.dat
// (RArad, DErad at J1991.25; pmRA*, pmDE), rows read from a public copy of the file for a
// sample of HIP 1..3231 with V <= 7.5. Stellarium's positions for such stars are not the
// Hipparcos ones (they agree with HIP2 to ~20 mas rms, as Tycho-2-based J2000 positions
// would): this bounds their accuracy.
TEST(CommittedCatalog, FainterStarsAgreeWithHipparcos2AtTheTwentyMasLevel) {
  struct Hip2 {
    std::uint32_t hip;
    double ra_rad, dec_rad, pm_ra_cosdec, pm_dec;
  };
  const std::vector<Hip2> sample = {
      {3, 0.0000874051, 0.6782224871, 4.27, -3.43},
      {19, 0.0009305554, 0.6685324234, -3.39, -15.39},
      {25, 0.0013851983, -0.7730115146, 58.04, -109.17},
      {34, 0.0017360768, 0.4698118855, 42.43, -53.29},
      {43, 0.0022530292, 1.0395135273, -80.81, -23.64},
      {58, 0.0030327434, 1.0851759991, -48.18, -43.40},
      {677, 0.0365914186, 0.5077307372, 137.46, -163.44},
      {695, 0.0372968161, 1.1031187563, -10.11, -4.17},
      {696, 0.0373418797, -0.3067946765, 14.58, -47.76},
      {699, 0.0378897614, 0.6392692173, -114.52, -125.06},
      {716, 0.0386931403, 0.4444105974, 104.61, 54.70},
      {729, 0.0394399454, 0.3178598033, 140.02, -25.64},
      {1063, 0.0576424310, 1.0828183989, 72.61, -19.62},
      {1066, 0.0577277404, -0.6601335306, -8.20, -3.93},
      {1074, 0.0581447987, -1.4834255081, 10.82, 17.70},
      {1075, 0.0582140417, 0.8678369639, 41.05, -7.53},
      {1076, 0.0584636763, 0.4710229203, -18.40, -32.50},
      {1086, 0.0589728807, 0.7162085428, -123.20, -146.41},
      {1093, 0.0595332561, 0.7496083297, 20.82, -1.20},
      {1096, 0.0597935546, -0.4541722693, 37.89, -78.67},
      {1099, 0.0599505717, -0.4587594995, -3.34, 10.31},
      {1101, 0.0600031919, -0.8496984053, -16.33, -21.57},
      {1102, 0.0600260756, -0.4051712306, 126.76, -75.26},
      {1103, 0.0600419432, 0.1430038409, 116.72, -3.79},
      {1107, 0.0601840602, 0.0241487660, -25.67, -14.22},
      {1114, 0.0605751490, -0.9948339853, 106.69, 45.18},
      {1115, 0.0607660010, -0.3062246533, 17.11, 4.74},
      {1118, 0.0608090450, 1.0471860845, 7.67, -9.44},
      {2080, 0.1146452668, 0.0667720149, 16.70, -0.33},
      {2086, 0.1150272881, -0.3262649280, 21.70, -12.12},
      {2101, 0.1163153198, 0.9885755565, 15.83, -0.22},
      {2135, 0.1181376071, 0.4370672383, 100.53, -17.29},
      {3175, 0.1766096498, -0.2882690052, 42.36, -34.26},
      {3185, 0.1768893980, -0.4154580568, 635.18, -363.56},
      {3193, 0.1776149726, -0.0759533341, -14.64, -14.83},
      {3206, 0.1780961579, 0.7014268688, 355.07, -668.18},
      {3231, 0.1794195125, 0.6886837342, -15.30, -2.48},
  };
  double sum2 = 0.0;
  double worst = 0.0;
  for (const Hip2& h : sample) {
    const Reference r{h.hip, "", h.ra_rad * kRadToDeg, h.dec_rad * kRadToDeg, h.pm_ra_cosdec,
                      h.pm_dec};
    const double residual = ResidualMas(r, kHipparcosToJ2000Years);
    EXPECT_LT(residual, 80.0) << "HIP " << h.hip;
    sum2 += residual * residual;
    worst = std::max(worst, residual);
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(sample.size()));
  EXPECT_LT(rms, 30.0);
  std::printf("%zu fainter stars vs HIP2 at J2000: rms %.1f mas, worst %.1f mas\n",
              sample.size(), rms, worst);
}

TEST(CommittedCatalog, ProperMotionsAreHipPmValuesAndHipparcosForBrightStars) {
  // (1) hip_pm.dat values, read once from stellarium-data 0.22.2-1 with
  //     grep -P '^(32349|91262|11767|69673|30438|19|1103)\t' hip_pm.dat
  struct Pm {
    std::uint32_t hip;
    double ra, dec;
  };
  const std::vector<Pm> hip_pm = {{32349, -546.01, -1223.07}, {91262, 200.94, 286.23},
                                  {11767, 44.48, -11.85},     {69673, -1093.39, -2000.06},
                                  {30438, 19.93, 23.24},      {19, -3.17, -15.37},
                                  {1103, 119.40, 2.40}};
  for (const Pm& p : hip_pm) {
    const CatalogStar* s = Committed().FindHip(p.hip);
    ASSERT_NE(s, nullptr) << p.hip;
    EXPECT_NEAR(s->pm_ra_cosdec_mas_per_yr, p.ra, 0.005) << p.hip;
    EXPECT_NEAR(s->pm_dec_mas_per_yr, p.dec, 0.005) << p.hip;
    EXPECT_FALSE(s->Has(kStarFlagNoProperMotion));
  }
  // (2) van Leeuwen (2007) HIP2 values (I/311: hip2.dat rows; Vega from VizieR I/311/hip2;
  //     Sirius as quoted with its HIP2 parallax 379.21 +- 1.58). For bright stars hip_pm.dat
  //     is HIP2; for fainter ones it is not (HIP 19: -3.17 vs HIP2 -3.39; HIP 1103: 119.40,
  //     2.40 vs 116.72, -3.79): see docs/catalog.md.
  const std::vector<Pm> hip2 = {{32349, -546.01, -1223.07}, {91262, 200.94, 286.23},
                                {677, 137.46, -163.44},     {1067, 1.98, -9.28},
                                {3179, 50.88, -32.13},      {1086, -123.20, -146.41},
                                {2101, 15.83, -0.22},       {3231, -15.30, -2.48}};
  for (const Pm& p : hip2) {
    const CatalogStar* s = Committed().FindHip(p.hip);
    ASSERT_NE(s, nullptr) << p.hip;
    EXPECT_NEAR(s->pm_ra_cosdec_mas_per_yr, p.ra, 0.1) << p.hip;
    EXPECT_NEAR(s->pm_dec_mas_per_yr, p.dec, 0.1) << p.hip;
  }
}

TEST(CommittedCatalog, ParallaxesMatchHipparcos2ForBrightStars) {
  // HIP2 (I/311) parallaxes in mas.
  const std::map<std::uint32_t, double> hip2 = {
      {32349, 379.21}, {91262, 130.23}, {677, 33.62}, {1067, 8.33}, {3179, 14.29}};
  for (const auto& [hip, parallax] : hip2) {
    const CatalogStar* s = Committed().FindHip(hip);
    ASSERT_NE(s, nullptr) << hip;
    EXPECT_NEAR(s->parallax_mas, parallax, 0.005) << hip;
  }
  std::size_t without = 0;
  for (const CatalogStar& s : Committed()) {
    EXPECT_GE(s.parallax_mas, 0.0);
    if (s.Has(kStarFlagNoParallax)) {
      EXPECT_EQ(s.parallax_mas, 0.0) << s.hip;
      ++without;
    }
  }
  // 43 source records; the two of HIP 56769 are one merged record now.
  EXPECT_EQ(without, 43u - 1u);
}

TEST(CommittedCatalog, CountsPerMagnitudeBin) {
  // Bins (lo, hi]; the first is V <= 2. Source magnitudes come in 0.05 mag steps, merged
  // records' combined magnitudes in 0.01 mag steps.
  const std::vector<std::pair<double, double>> bins = {
      {-10, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 6}, {6, 7}, {7, 7.5}};
  // Before merging (the 26913 source records): 51, 130, 355, 1171, 3568, 10986, 10652. A
  // merged pair leaves the bins of its two records and counts once in the bin of its combined
  // magnitude, at least 0.75 mag brighter than the fainter record: merged records per bin
  // 5, 13, 31, 75, 161, 123, 0.
  const std::vector<std::size_t> expected = {52, 132, 359, 1161, 3587, 10786, 10428};
  const std::vector<std::size_t> expected_merged = {5, 13, 31, 75, 161, 123, 0};
  std::vector<std::size_t> counts(bins.size(), 0);
  std::vector<std::size_t> merged(bins.size(), 0);
  std::size_t total = 0;
  for (const CatalogStar& s : Committed()) {
    for (std::size_t i = 0; i < bins.size(); ++i) {
      if (s.v_mag > bins[i].first + 1e-9 && s.v_mag <= bins[i].second + 1e-9) {
        ++counts[i];
        if (s.Has(kStarFlagMergedComponents)) ++merged[i];
      }
    }
    EXPECT_LE(s.v_mag, 7.5);
    if (!s.Has(kStarFlagMergedComponents)) {
      EXPECT_NEAR(s.v_mag * 20.0, std::round(s.v_mag * 20.0), 1e-9) << s.hip;
    }
    ++total;
  }
  EXPECT_EQ(counts, expected);
  EXPECT_EQ(merged, expected_merged);
  std::size_t binned = 0;
  for (std::size_t n : counts) binned += n;
  EXPECT_EQ(binned, total);
  // The 1485 source records at V = 7.50 (stars_2) less the 22 of them merged into a brighter
  // record.
  std::size_t at_limit = 0;
  for (const CatalogStar& s : Committed()) at_limit += s.v_mag == 7.5 ? 1 : 0;
  EXPECT_EQ(at_limit, 1485u - 22u);
}

// The multiplicity flags after merging (docs/catalog.md, "Columns"): component index != 0;
// the HIP number has a source record (any V) that this record does not hold; not the record
// FindHip returns. A merged record is the only record of its HIP number here.
TEST(CommittedCatalog, FlagsAreConsistent) {
  const StarCatalog& catalog = Committed();
  std::map<std::uint32_t, int> per_hip;
  for (const CatalogStar& s : catalog) ++per_hip[s.hip];
  std::size_t approx_pm = 0;
  std::map<std::uint32_t, std::size_t> flag_counts;
  for (std::size_t i = 0; i < catalog.size(); ++i) {
    const CatalogStar& s = catalog[i];
    EXPECT_EQ(s.Has(kStarFlagComponent), s.component != 0) << s.hip;
    EXPECT_EQ(s.Has(kStarFlagSecondary), catalog.IndexOfHip(s.hip) != i) << s.hip;
    if (per_hip[s.hip] > 1) {
      EXPECT_TRUE(s.Has(kStarFlagSharedHip)) << s.hip;
      EXPECT_FALSE(s.Has(kStarFlagMergedComponents)) << s.hip;
    }
    if (s.Has(kStarFlagMergedComponents)) {
      EXPECT_EQ(per_hip[s.hip], 1) << s.hip;
      EXPECT_FALSE(s.Has(kStarFlagSecondary)) << s.hip;
    }
    if (s.Has(kStarFlagNoProperMotion)) ++approx_pm;
    for (std::uint32_t bit = 1; bit <= kStarFlagsKnown; bit <<= 1) {
      if (s.flags & bit) ++flag_counts[bit];
    }
  }
  // Before merging: component 3154, shared HIP 2823, secondary 532. Each of the 408 merged
  // pairs (all of components >= 1) left one record with kStarFlagComponent and no secondary;
  // 124 secondaries remain in the 121 HIP numbers kept apart (118 pairs, 3 triples). Only 14
  // merged records keep kStarFlagSharedHip: their HIP numbers have source records fainter
  // than V 7.5.
  EXPECT_EQ(flag_counts[kStarFlagComponent], 3154u - 408u);
  EXPECT_EQ(flag_counts[kStarFlagSecondary], 532u - 408u);
  EXPECT_EQ(flag_counts[kStarFlagSharedHip], 2823u - 816u + 14u);
  EXPECT_EQ(flag_counts[kStarFlagMergedComponents], 408u);
  // HIP numbers absent from hip_pm.dat, e.g. xi UMa (55203): the binary has no motion for
  // them either (xi UMa really moves by ~0.7"/yr), so they are flagged and not used.
  EXPECT_EQ(approx_pm, 10u);
  const CatalogStar* xi_uma = catalog.FindHip(55203);
  ASSERT_NE(xi_uma, nullptr);
  EXPECT_TRUE(xi_uma->Has(kStarFlagNoProperMotion));
  EXPECT_EQ(xi_uma->pm_ra_cosdec_mas_per_yr, 0.0);
}

TEST(CommittedCatalog, NavigationStarsForSensorA1) {
  const StarCatalog& catalog = Committed();
  const NavigationStarParams params = NavigationStarParamsFor(6.5, 0.013, 94.938);
  EXPECT_NEAR(params.min_separation_rad * kRadToArcsec, 56.49, 0.01);
  const NavigationStarSelection nav = SelectNavigationStars(catalog, params);
  std::printf("navigation stars V <= 6.5, 56.5\": kept %zu, dropped %zu by magnitude, %zu by "
              "flags, %zu blended (%zu close pairs)\n",
              nav.indices.size(), nav.dropped_magnitude, nav.dropped_flags, nav.dropped_blended,
              nav.close_pairs);
  // 9,289 records have V <= 6.5 (9,323 before merging); a few percent are in close pairs.
  EXPECT_EQ(nav.indices.size() + nav.dropped_blended + nav.dropped_flags, 9289u);
  EXPECT_EQ(nav.dropped_magnitude, catalog.size() - 9289u);
  EXPECT_EQ(nav.dropped_flags, 4u);  // kStarFlagNoProperMotion with V <= 6.5
  // Measured with this catalog: 9,046 kept, 239 blended in 178 close pairs. Before merging,
  // 8,696 kept and 623 blended in 469 pairs: the 350 stars gained are all merged records whose
  // components used to blend with each other. Loose bounds: a rebuilt catalog may move a few,
  // a broken pair search moves hundreds.
  EXPECT_GT(nav.indices.size(), 8900u);
  EXPECT_LT(nav.indices.size(), 9200u);
  EXPECT_GT(nav.dropped_blended, 150u);
  EXPECT_LT(nav.dropped_blended, 350u);
  // The bright stars everyone knows stay; Arcturus is one record with its (fake) companion.
  for (std::uint32_t hip : {32349u, 91262u, 11767u, 69673u, 30438u, 27989u, 24436u}) {
    EXPECT_NE(std::find(nav.hips.begin(), nav.hips.end(), hip), nav.hips.end()) << hip;
  }
  // Stars that blended with their own components (within 2.5 mag) and were dropped before
  // merging: Mintaka (25930, V 2.40 + 3.75, 0.27" apart), Avior (41037, 2.15 + 4.10) and
  // Porrima (61941, 3.40 + 3.45).
  for (std::uint32_t hip : {25930u, 41037u, 61941u}) {
    EXPECT_NE(std::find(nav.hips.begin(), nav.hips.end(), hip), nav.hips.end()) << hip;
  }
  // No two kept stars are closer than the separation (brute force on the kept set).
  std::vector<Vec3> kept;
  for (std::size_t i : nav.indices) {
    EXPECT_LE(catalog[i].v_mag, 6.5);
    kept.push_back(catalog[i].UnitVectorIcrs());
  }
  const double min_cos = std::cos(params.min_separation_rad);
  std::size_t close = 0;
  for (std::size_t a = 0; a < kept.size(); ++a) {
    for (std::size_t b = a + 1; b < kept.size(); ++b) {
      if (kept[a].dot(kept[b]) > min_cos) ++close;
    }
  }
  EXPECT_EQ(close, 0u);
}

// --- the file format ------------------------------------------------------------------------

std::string Csv(const std::vector<std::string>& rows) {
  std::string text = "# test catalog\n";
  text += kCatalogHeader;
  text += "\n";
  for (const std::string& row : rows) text += row + "\n";
  return text;
}

const std::string kSirius = "32349,0,101.2871550011,-16.7161160076,-546.01,-1223.07,379.21,-1.45,0.004,0";
const std::string kVega = "91262,0,279.2347350064,38.7836919953,200.94,286.23,130.23,0.00,0.004,0";

TEST(CatalogFile, ParsesValidRows) {
  const auto loaded = ParseCatalog(Csv({kSirius, kVega}), "ok.csv");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  ASSERT_EQ(loaded.value.size(), 2u);
  const CatalogStar* sirius = loaded.value.FindHip(32349);
  ASSERT_NE(sirius, nullptr);
  EXPECT_NEAR(sirius->ra_rad * kRadToDeg, 101.2871550011, 1e-12);
  EXPECT_NEAR(sirius->dec_rad * kRadToDeg, -16.7161160076, 1e-12);
  EXPECT_DOUBLE_EQ(sirius->pm_ra_cosdec_mas_per_yr, -546.01);
  EXPECT_DOUBLE_EQ(sirius->parallax_mas, 379.21);
  EXPECT_DOUBLE_EQ(sirius->v_mag, -1.45);
}

TEST(CatalogFile, MalformedLineNamesFileLineColumnAndValue) {
  // Line 1 comment, 2 header, 3 Sirius, 4 the bad row.
  const std::string bad =
      "91262,0,279.2347350064,38.78x,200.94,286.23,130.23,0.00,0.004,0";
  const auto loaded = ParseCatalog(Csv({kSirius, bad}), "bad.csv");
  ASSERT_EQ(loaded.errors.size(), 1u) << loaded.ErrorText();
  const ConfigError& e = loaded.errors[0];
  EXPECT_EQ(e.file, "bad.csv");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.key, "dec_deg");
  EXPECT_EQ(e.value, "38.78x");
  EXPECT_EQ(e.column, static_cast<int>(bad.find("38.78x")) + 1);
  EXPECT_EQ(e.problem, "not a number");
  EXPECT_THAT(e.ToString(), HasSubstr("bad.csv:4:"));
  EXPECT_THAT(e.ToString(), HasSubstr("dec_deg"));
  EXPECT_THAT(e.ToString(), HasSubstr("38.78x"));
  EXPECT_EQ(loaded.value.size(), 1u);  // the good row is still there
}

TEST(CatalogFile, OutOfRangeValuesNameTheColumnAndRange) {
  const auto loaded = ParseCatalog(
      Csv({"32349,0,360.0,-16.7,-546.01,-1223.07,379.21,-1.45,0.004,0",
           "32350,0,10.0,-91.5,0,0,1,5,0.5,0", "32351,0,10.0,10.0,0,0,1,5,0.5,128",
           "0,0,10.0,10.0,0,0,1,5,0.5,0"}),
      "range.csv");
  ASSERT_EQ(loaded.errors.size(), 4u) << loaded.ErrorText();
  EXPECT_EQ(loaded.errors[0].key, "ra_deg");
  EXPECT_EQ(loaded.errors[0].line, 3);
  EXPECT_EQ(loaded.errors[0].problem, "out of range");
  EXPECT_EQ(loaded.errors[0].allowed, "[0, 360) deg");
  EXPECT_EQ(loaded.errors[1].key, "dec_deg");
  EXPECT_EQ(loaded.errors[1].value, "-91.5");
  EXPECT_EQ(loaded.errors[2].key, "flags");
  EXPECT_EQ(loaded.errors[2].problem, "unknown flag bits");
  EXPECT_EQ(loaded.errors[3].key, "hip");
  EXPECT_EQ(loaded.errors[3].line, 6);
}

TEST(CatalogFile, WrongFieldCountAndDuplicatesAreErrors) {
  const auto loaded =
      ParseCatalog(Csv({kSirius, "1,0,10.0,10.0", kSirius}), "rows.csv");
  ASSERT_EQ(loaded.errors.size(), 2u) << loaded.ErrorText();
  EXPECT_EQ(loaded.errors[0].line, 4);
  EXPECT_EQ(loaded.errors[0].problem, "wrong number of fields");
  EXPECT_EQ(loaded.errors[0].value, "4 fields");
  EXPECT_EQ(loaded.errors[1].line, 5);
  EXPECT_THAT(loaded.errors[1].problem, HasSubstr("first on line 3"));
}

TEST(CatalogFile, HeaderMustNameTheColumns) {
  const auto loaded = ParseCatalog(
      "# x\nhip,component,ra,dec_deg,pm_ra_cosdec_mas_per_yr,pm_dec_mas_per_yr,parallax_mas,"
      "v_mag,b_v,flags\n" + kSirius + "\n",
      "header.csv");
  ASSERT_EQ(loaded.errors.size(), 1u) << loaded.ErrorText();
  EXPECT_EQ(loaded.errors[0].line, 2);
  EXPECT_EQ(loaded.errors[0].key, "ra_deg");
  EXPECT_EQ(loaded.errors[0].value, "ra");
  EXPECT_EQ(loaded.errors[0].column, 15);

  const auto empty = ParseCatalog("# only comments\n", "empty.csv");
  ASSERT_EQ(empty.errors.size(), 1u);
  EXPECT_EQ(empty.errors[0].problem, "no header line");
}

TEST(CatalogFile, ErrorsAreCapped) {
  std::vector<std::string> rows;
  for (int i = 1; i <= 200; ++i) rows.push_back(std::to_string(i) + ",0,x,0,0,0,0,5,0.5,0");
  const auto loaded = ParseCatalog(Csv(rows), "many.csv");
  ASSERT_EQ(loaded.errors.size(), static_cast<std::size_t>(kMaxCatalogErrors) + 1);
  EXPECT_THAT(loaded.errors.back().problem, HasSubstr("too many errors"));
}

TEST(CatalogFile, MissingFileNamesThePath) {
  const auto loaded = LoadCatalog("no/such/catalog.csv");
  ASSERT_EQ(loaded.errors.size(), 1u);
  EXPECT_EQ(loaded.errors[0].file, "no/such/catalog.csv");
  EXPECT_THAT(loaded.errors[0].problem, HasSubstr("cannot open"));
}

std::string TempDir() {
  char pattern[] = "/tmp/astrodeck_catalog_test_XXXXXX";
  const char* dir = ::mkdtemp(pattern);
  return dir != nullptr ? dir : "/tmp";
}

TEST(CatalogFile, WriteThenLoadRoundTripsAndLeavesNoTemporaryFile) {
  const auto parsed = ParseCatalog(Csv({kSirius, kVega}), "in.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.ErrorText();
  const std::string dir = TempDir();
  const std::string path = dir + "/catalog.csv";
  std::string error;
  ASSERT_TRUE(WriteCatalog(path, parsed.value, "line one\n\nline three", &error)) << error;
  const auto loaded = LoadCatalog(path);
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  ASSERT_EQ(loaded.value.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const CatalogStar& a = parsed.value[i];
    const CatalogStar& b = loaded.value[i];
    EXPECT_EQ(a.hip, b.hip);
    EXPECT_NEAR(a.ra_rad, b.ra_rad, 1e-15);
    EXPECT_NEAR(a.dec_rad, b.dec_rad, 1e-15);
    EXPECT_DOUBLE_EQ(a.pm_dec_mas_per_yr, b.pm_dec_mas_per_yr);
    EXPECT_DOUBLE_EQ(a.b_v, b.b_v);
    EXPECT_EQ(a.flags, b.flags);
  }
  // Byte-identical on a second write (deterministic), and the header comment is there.
  EXPECT_EQ(FormatCatalog(loaded.value, "line one\n\nline three"),
            FormatCatalog(parsed.value, "line one\n\nline three"));
  std::ifstream in(path);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(first, "# line one");
  EXPECT_EQ(second, "#");
  EXPECT_NE(::access((path + ".tmp." + std::to_string(::getpid())).c_str(), F_OK), 0);
  std::remove(path.c_str());
  ::rmdir(dir.c_str());
}

TEST(CatalogFile, WriteIntoMissingFolderFailsNamingTheFile) {
  const StarCatalog catalog(std::vector<CatalogStar>(1));
  std::string error;
  EXPECT_FALSE(WriteCatalog("/nonexistent-dir/catalog.csv", catalog, "", &error));
  EXPECT_THAT(error, HasSubstr("/nonexistent-dir/catalog.csv"));
  EXPECT_THAT(error, HasSubstr("cannot create"));
}

}  // namespace
}  // namespace astrodeck::io
