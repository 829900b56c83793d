// The catalog tool's readers for Debian's kstars-data files, its epoch check and its merge of
// close components, on synthetic data (the packages are not needed). The committed catalog itself
// is tested in tests/io/test_catalog_file.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "epoch_check.hpp"
#include "kstars_stars.hpp"
#include "astrodeck/core/hash.hpp"
#include "merge_components.hpp"

namespace astrodeck::tools {
namespace {

using ::testing::HasSubstr;

constexpr double kMas = kArcsecToRad / 1000.0;

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "catalog_tool_" + std::to_string(::getpid()) + "_" + name;
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

Vec3 Unit(double ra_deg, double dec_deg) {
  const double a = ra_deg * kDegToRad, d = dec_deg * kDegToRad;
  return Vec3(std::cos(d) * std::cos(a), std::cos(d) * std::sin(a), std::sin(d));
}

double AngleMas(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kMas;
}

// --- stars.dat -------------------------------------------------------------------------------

constexpr const char* kSiriusLine =
    "064508.92 -164258.0 -000546.0-001223.100379.2 -1.4400.01A0 1            , alp CMa, Sirius";

TEST(KStarsText, ParsesAFixedColumnLine) {
  KStarsTextStar s;
  std::string error;
  ASSERT_TRUE(ParseKStarsTextLine(kSiriusLine, &s, &error)) << error;
  EXPECT_NEAR(s.ra_deg, 15.0 * (6 + 45 / 60.0 + 8.92 / 3600.0), 1e-12);
  EXPECT_NEAR(s.dec_deg, -(16 + 42 / 60.0 + 58.0 / 3600.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.pm_ra_cosdec_mas_per_yr, -546.0);
  EXPECT_DOUBLE_EQ(s.pm_dec_mas_per_yr, -1223.1);
  EXPECT_DOUBLE_EQ(s.parallax_mas, 379.2);
  EXPECT_DOUBLE_EQ(s.v_mag, -1.44);
  EXPECT_FALSE(s.dec_seconds_rolled);

  const std::string vega =
      "183656.34 +384701.3 +000201.0+000287.500128.9 00.03-0.00A0 0            , alp Lyr, Vega";
  ASSERT_TRUE(ParseKStarsTextLine(vega, &s, &error)) << error;
  EXPECT_NEAR(s.dec_deg, 38 + 47 / 60.0 + 1.3 / 3600.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.v_mag, 0.03);
  EXPECT_DOUBLE_EQ(s.pm_ra_cosdec_mas_per_yr, 201.0);

  // Seconds "00.0" are marked: the file prints 59.05 .. 59.95 that way.
  const std::string caph =
      "000910.69 +590900.0 +000523.4-000180.400059.9 02.2800.38F2 0            , bet Cas, Caph";
  ASSERT_TRUE(ParseKStarsTextLine(caph, &s, &error)) << error;
  EXPECT_TRUE(s.dec_seconds_rolled);
}

TEST(KStarsText, BadColumnsAreNamed) {
  KStarsTextStar s;
  std::string error;
  std::string line = kSiriusLine;
  line[2] = '7';  // minutes 75
  EXPECT_FALSE(ParseKStarsTextLine(line, &s, &error));
  EXPECT_THAT(error, HasSubstr("RA"));
  line = kSiriusLine;
  line[10] = '*';
  EXPECT_FALSE(ParseKStarsTextLine(line, &s, &error));
  EXPECT_THAT(error, HasSubstr("Dec"));
  line = kSiriusLine;
  line[33] = 'x';
  EXPECT_FALSE(ParseKStarsTextLine(line, &s, &error));
  EXPECT_THAT(error, HasSubstr("mu_delta"));
  EXPECT_FALSE(ParseKStarsTextLine("064508.92 -1642", &s, &error));
  EXPECT_THAT(error, HasSubstr("too short"));
}

TEST(KStarsText, FileErrorsNameFileAndLine) {
  const std::string path = TempPath("stars.dat");
  WriteFile(path, std::string("# comment\n") + kSiriusLine + "\n" + kSiriusLine + "\n");
  KStarsTextFile file;
  std::string error;
  ASSERT_TRUE(ReadKStarsTextFile(path, &file, &error)) << error;
  ASSERT_EQ(file.stars.size(), 2u);
  EXPECT_EQ(file.stars[1].line, 3);
  EXPECT_EQ(file.size_bytes, 10u + 2u * (std::strlen(kSiriusLine) + 1));

  std::string bad = kSiriusLine;
  bad[40] = '?';
  WriteFile(path, std::string("# comment\n") + kSiriusLine + "\n" + bad + "\n");
  EXPECT_FALSE(ReadKStarsTextFile(path, &file, &error));
  EXPECT_THAT(error, HasSubstr(path + ":3: parallax"));
  EXPECT_FALSE(ReadKStarsTextFile(path + ".missing", &file, &error));
  EXPECT_THAT(error, HasSubstr("cannot open"));
  std::remove(path.c_str());
}

TEST(KStarsText, Fnv1a64MatchesTheReferenceValues) {
  EXPECT_EQ(astrodeck::Fnv1a64::Of(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(astrodeck::Fnv1a64::Of("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(astrodeck::Fnv1a64::Of("foobar"), 0x85944171f73967e8ull);
}

// --- namedstars.dat / unnamedstars.dat ---------------------------------------------------------

void Put16(std::string* s, int v) {
  s->push_back(static_cast<char>(v & 0xff));
  s->push_back(static_cast<char>((v >> 8) & 0xff));
}
void Put32(std::string* s, std::int64_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

struct Record {
  std::int32_t ra, dec, dra, ddec, plx, hd;
  std::int16_t mag, bv;
};

// A level-0 file (8 trixels): records go to trixels 2 and 5.
std::string BinaryFile(const std::vector<Record>& in_trixel2,
                       const std::vector<Record>& in_trixel5) {
  std::string s(124, '\0');
  std::memcpy(&s[0], "KStars Star Data v1.0. test", 27);
  Put16(&s, 0x4b53);
  s.push_back(1);
  Put16(&s, 11);
  struct F {
    const char* name;
    int size, type, scale;
  };
  const F fields[] = {{"RA", 4, 5, 1000000}, {"Dec", 4, 5, 100000},   {"dRA", 4, 5, 10},
                      {"dDec", 4, 5, 10},    {"parallax", 4, 5, 10},  {"HD", 4, 5, 10},
                      {"mag", 2, 3, 100},    {"bv_index", 2, 3, 100}, {"spec_type", 2, 7, 0},
                      {"flags", 1, 0, 0},    {"unused", 1, 0, 100}};
  for (const F& f : fields) {
    std::string name(10, '\0');
    std::memcpy(&name[0], f.name, std::strlen(f.name));
    s += name;
    s.push_back(static_cast<char>(f.size));
    s.push_back(static_cast<char>(f.type));
    Put32(&s, f.scale);
  }
  Put32(&s, 8);
  std::size_t offset = s.size() + 8 * 12 + 5;
  for (int t = 0; t < 8; ++t) {
    const std::size_t n = t == 2 ? in_trixel2.size() : t == 5 ? in_trixel5.size() : 0;
    Put32(&s, t);
    Put32(&s, static_cast<std::int64_t>(offset));
    Put32(&s, static_cast<std::int64_t>(n));
    offset += 32 * n;
  }
  Put16(&s, 800);
  s.push_back(0);  // HTM level 0
  Put16(&s, 2);
  for (const auto* list : {&in_trixel2, &in_trixel5}) {
    for (const Record& r : *list) {
      Put32(&s, r.ra);
      Put32(&s, r.dec);
      Put32(&s, r.dra);
      Put32(&s, r.ddec);
      Put32(&s, r.plx);
      Put32(&s, r.hd);
      Put16(&s, r.mag);
      Put16(&s, r.bv);
      s += "A0";
      s.push_back(1);
      s.push_back(0);
    }
  }
  return s;
}

TEST(KStarsBinary, DecodesRecordsWithTheHeaderScales) {
  const std::string path = TempPath("named.dat");
  WriteFile(path, BinaryFile({{6752569, -1671314, -5460, -12231, 3790, 48915, -144, 0}},
                             {{18615607, 3878299, 2010, 2875, 1280, 172167, 3, 0},
                              {2529756, 8926414, 455, -143, 76, 8890, 200, 60}}));
  KStarsBinaryFile file;
  std::string error;
  ASSERT_TRUE(ReadKStarsBinaryFile(path, &file, &error)) << error;
  ASSERT_EQ(file.stars.size(), 3u);
  EXPECT_EQ(file.htm_level, 0);
  EXPECT_DOUBLE_EQ(file.faint_v_mag, 8.0);
  const KStarsBinaryStar& sirius = file.stars[0];
  EXPECT_NEAR(sirius.ra_deg, 6.752569 * 15.0, 1e-12);
  EXPECT_NEAR(sirius.dec_deg, -16.71314, 1e-12);
  EXPECT_NEAR(sirius.pm_ra_cosdec_mas_per_yr, -546.0, 1e-12);
  EXPECT_NEAR(sirius.pm_dec_mas_per_yr, -1223.1, 1e-12);
  EXPECT_NEAR(sirius.parallax_mas, 379.0, 1e-12);
  EXPECT_EQ(sirius.hd, 48915u);
  EXPECT_NEAR(sirius.v_mag, -1.44, 1e-12);
  EXPECT_EQ(file.stars[2].hd, 8890u);
  std::remove(path.c_str());
}

TEST(KStarsBinary, CorruptFilesAreRejectedNamingTheProblem) {
  const std::string path = TempPath("bad.dat");
  const std::string good =
      BinaryFile({{6752569, -1671314, -5460, -12231, 3790, 48915, -144, 0}}, {});
  KStarsBinaryFile file;
  std::string error;
  auto expect_error = [&](const std::string& bytes, const std::string& what) {
    WriteFile(path, bytes);
    EXPECT_FALSE(ReadKStarsBinaryFile(path, &file, &error)) << what;
    EXPECT_THAT(error, HasSubstr(path + ": "));
    EXPECT_THAT(error, HasSubstr(what));
  };
  std::string swapped = good;
  std::swap(swapped[124], swapped[125]);
  expect_error(swapped, "big-endian");
  std::string version = good;
  version[126] = 2;
  expect_error(version, "format version 2");
  std::string field = good;
  field[129 + 16 + 12] = 4;  // scale of Dec
  expect_error(field, "field 2 is \"Dec\"");
  expect_error(good + std::string(32, '\0'), "records end at byte");
  expect_error(good.substr(0, good.size() - 1), "runs past the end");
  expect_error(good.substr(0, 100), "too short");
  std::remove(path.c_str());
}

// --- the epoch check -----------------------------------------------------------------------------

// Rounds like stars.dat: 0.01 s of RA, 0.1" of Dec.
KStarsTextStar TextAt(const Vec3& u, double pm_ra, double pm_dec, double v) {
  KStarsTextStar t;
  double ra = std::atan2(u.y(), u.x()) * kRadToDeg;
  if (ra < 0) ra += 360.0;
  const double dec = std::atan2(u.z(), std::hypot(u.x(), u.y())) * kRadToDeg;
  t.ra_deg = std::round(ra * 240.0 * 100.0) / (240.0 * 100.0);
  t.dec_deg = std::round(dec * 36000.0) / 36000.0;
  t.pm_ra_cosdec_mas_per_yr = pm_ra;
  t.pm_dec_mas_per_yr = pm_dec;
  t.v_mag = v;
  t.line = 42;
  return t;
}

// Rounds like the binary files: 1e-6 h, 1e-5 deg.
KStarsBinaryStar BinaryAt(const Vec3& u, double v) {
  KStarsBinaryStar k;
  double ra = std::atan2(u.y(), u.x()) * kRadToDeg;
  if (ra < 0) ra += 360.0;
  k.ra_deg = std::round(ra / 15.0 * 1e6) * 15e-6;
  k.dec_deg = std::round(std::atan2(u.z(), std::hypot(u.x(), u.y())) * kRadToDeg * 1e5) * 1e-5;
  k.v_mag = v;
  return k;
}

// Moves u by (east, north) mas, linearly in the tangent plane.
Vec3 Offset(const Vec3& u, double east_mas, double north_mas) {
  const Vec3 east = Vec3::UnitZ().cross(u).normalized();
  const Vec3 north = u.cross(east);
  return (u + east_mas * kMas * east + north_mas * kMas * north).normalized();
}

struct Scenario {
  Vec3 j2000 = Unit(168.527, 20.52);      // the true J2000.0 position
  double pm_ra = 143.3, pm_dec = -130.4;  // mas/yr (Zosma-like)
  double v = 2.55;
  Vec3 j1991() const { return Offset(j2000, -pm_ra * 8.75, -pm_dec * 8.75); }
  EpochInput Input(const Vec3& stellarium) const {
    EpochInput in;
    in.unit_icrs = stellarium;
    in.v_mag = v;
    in.pm_ra_cosdec_mas_per_yr = pm_ra;
    in.pm_dec_mas_per_yr = pm_dec;
    in.parallax_mas = 20.0;
    return in;
  }
};

TEST(EpochCheck, PropagationAgreesWithTheLinearTangentPlaneMotion) {
  const Scenario s;
  Vec3 carried;
  ASSERT_TRUE(PropagateJ1991ToJ2000(s.j1991(), s.pm_ra, s.pm_dec, 20.0, &carried));
  EXPECT_LT(AngleMas(carried, s.j2000), 0.1);
  // Fast and near the pole still fine at the 0.1 mas level over 8.75 yr.
  const Vec3 polar = Unit(37.95, 89.264);
  ASSERT_TRUE(
      PropagateJ1991ToJ2000(Offset(polar, -44.5 * 8.75, 11.9 * 8.75), 44.5, -11.9, 7.5, &carried));
  EXPECT_LT(AngleMas(carried, polar), 0.1);
}

TEST(EpochCheck, CorrectPositionIsLeftAlone) {
  const Scenario s;
  const KStarsReference ref({TextAt(s.j2000, s.pm_ra, s.pm_dec, 2.56)},
                            {BinaryAt(s.j1991(), 2.56)});
  const EpochResult r = ref.Check(s.Input(Offset(s.j2000, 3, -2)));
  EXPECT_EQ(r.verdict, EpochVerdict::kJ2000);
  EXPECT_LE(r.fit_j2000, 1.0);
  EXPECT_GT(r.fit_stale, 1.0);
  EXPECT_EQ(r.text_line, 42);
}

TEST(EpochCheck, StalePositionIsCorrectedFromTheBinaryJ1991Position) {
  const Scenario s;
  const KStarsReference ref({TextAt(s.j2000, s.pm_ra, s.pm_dec, 2.56)},
                            {BinaryAt(s.j1991(), 2.56)});
  // Stellarium's stale position: ~J1991.7 (0.45 yr after J1991.25) plus 20 mas of noise.
  const Vec3 stale = Offset(s.j1991(), s.pm_ra * 0.45 + 12, s.pm_dec * 0.45 - 16);
  const EpochResult r = ref.Check(s.Input(stale));
  ASSERT_EQ(r.verdict, EpochVerdict::kStale);
  EXPECT_EQ(r.source, CorrectionSource::kKStarsJ1991);
  EXPECT_GT(AngleMas(stale, s.j2000), 1500.0);
  // Only the binary rounding remains (27 mas x cos Dec, 18 mas: at most 31 mas here).
  EXPECT_LT(AngleMas(r.corrected_icrs, s.j2000), 31.5);
}

TEST(EpochCheck, BinaryPositionAlreadyAtJ2000IsUsedAsIs) {
  const Scenario s;
  const KStarsReference ref({TextAt(s.j2000, s.pm_ra, s.pm_dec, 2.56)}, {BinaryAt(s.j2000, 2.56)});
  const EpochResult r = ref.Check(s.Input(s.j1991()));
  ASSERT_EQ(r.verdict, EpochVerdict::kStale);
  EXPECT_EQ(r.source, CorrectionSource::kKStarsJ2000);
  EXPECT_LT(AngleMas(r.corrected_icrs, s.j2000), 31.5);
}

TEST(EpochCheck, WithoutABinaryMatchStellariumIsCarriedAndKeptInTheReferenceBox) {
  const Scenario s;
  // The binary star is too faint to be the same star: no usable match.
  const KStarsReference ref({TextAt(s.j2000, s.pm_ra, s.pm_dec, 2.56)}, {BinaryAt(s.j1991(), 4.0)});
  const Vec3 stale = Offset(s.j1991(), s.pm_ra * 0.45, s.pm_dec * 0.45);
  const EpochResult r = ref.Check(s.Input(stale));
  ASSERT_EQ(r.verdict, EpochVerdict::kStale);
  EXPECT_EQ(r.source, CorrectionSource::kStellarium);
  // S + m is 0.45 yr of motion (87 mas) ahead; the reference box (150 x cos Dec, 100 mas,
  // + 20) holds it, so it stays there.
  EXPECT_NEAR(AngleMas(r.corrected_icrs, s.j2000), 0.45 * std::hypot(s.pm_ra, s.pm_dec), 1.0);
}

TEST(EpochCheck, SmallMotionIsUndecided) {
  Scenario s;
  s.pm_ra = 2.0;
  s.pm_dec = -3.0;
  const KStarsReference ref({TextAt(s.j2000, s.pm_ra, s.pm_dec, 2.56)}, {});
  EXPECT_EQ(ref.Check(s.Input(s.j2000)).verdict, EpochVerdict::kUndecided);
  EXPECT_EQ(ref.Check(s.Input(s.j1991())).verdict, EpochVerdict::kUndecided);
}

TEST(EpochCheck, NoReferenceAndInconsistentReference) {
  const Scenario s;
  // Too faint, or too far: no reference.
  const KStarsReference faint({TextAt(s.j2000, s.pm_ra, s.pm_dec, 4.0)}, {});
  EXPECT_EQ(faint.Check(s.Input(s.j2000)).verdict, EpochVerdict::kNoReference);
  const KStarsReference far({TextAt(Offset(s.j2000, 0, 60000), s.pm_ra, s.pm_dec, 2.5)}, {});
  EXPECT_EQ(far.Check(s.Input(s.j2000)).verdict, EpochVerdict::kNoReference);
  // 0.5" away: neither hypothesis fits.
  const KStarsReference off({TextAt(Offset(s.j2000, 0, 500), s.pm_ra, s.pm_dec, 2.5)}, {});
  EXPECT_EQ(off.Check(s.Input(s.j2000)).verdict, EpochVerdict::kInconsistent);
}

TEST(EpochCheck, RolledDeclinationSecondsWidenTheBoxTowardsTheEquator) {
  const Scenario s;
  // True Dec seconds 59.3: stars.dat prints the next minute, 00.0 (0.7" too far north here).
  KStarsTextStar t = TextAt(Offset(s.j2000, 0, 700), s.pm_ra, s.pm_dec, 2.56);
  const KStarsReference plain({t}, {});
  EXPECT_EQ(plain.Check(s.Input(s.j2000)).verdict, EpochVerdict::kInconsistent);
  t.dec_seconds_rolled = true;
  const KStarsReference rolled({t}, {});
  EXPECT_EQ(rolled.Check(s.Input(s.j2000)).verdict, EpochVerdict::kJ2000);
  // The widening is one-sided: 0.7" the other way is still inconsistent.
  KStarsTextStar south = TextAt(Offset(s.j2000, 0, -700), s.pm_ra, s.pm_dec, 2.56);
  south.dec_seconds_rolled = true;
  EXPECT_EQ(KStarsReference({south}, {}).Check(s.Input(s.j2000)).verdict,
            EpochVerdict::kInconsistent);
}

TEST(EpochCheck, ReferenceMotionIsReplacedByStellariumsOwn) {
  Scenario s;
  // stars.dat carried the star with a motion 10 mas/yr off (87.5 mas over 8.75 yr) from the
  // one Stellarium has; with Stellarium's motion the J2000 position is where Stellarium is.
  const Vec3 text_j2000 = Offset(s.j1991(), (s.pm_ra + 10.0) * 8.75, s.pm_dec * 8.75);
  const KStarsReference ref({TextAt(text_j2000, s.pm_ra + 10.0, s.pm_dec, 2.56)}, {});
  const EpochResult r = ref.Check(s.Input(Offset(s.j2000, 0, 0)));
  EXPECT_EQ(r.verdict, EpochVerdict::kJ2000);
  EXPECT_LT(r.fit_j2000, 0.6);
}

// --- merging close components ------------------------------------------------------------

CatalogStar StarRecord(std::uint32_t hip, std::uint32_t component, const Vec3& u, double v_mag) {
  CatalogStar s;
  s.hip = hip;
  s.component = component;
  s.ra_rad = WrapTwoPi(std::atan2(u.y(), u.x()));
  s.dec_rad = std::atan2(u.z(), std::hypot(u.x(), u.y()));
  s.v_mag = v_mag;
  s.b_v = 0.5 + 0.1 * component;
  s.pm_ra_cosdec_mas_per_yr = -1093.39;
  s.pm_dec_mas_per_yr = -2000.06;
  s.parallax_mas = 88.85;
  return s;
}

ComponentRecord AsStored(const CatalogStar& s) {
  ComponentRecord r;
  r.star = s;
  r.source_icrs = s.UnitVectorIcrs();
  return r;
}

TEST(MergeComponents, CombinedMagnitudeAndPhotocentre) {
  EXPECT_NEAR(CombinedMagnitude({5.0, 5.0}), 5.0 - 2.5 * std::log10(2.0), 1e-12);
  EXPECT_NEAR(CombinedMagnitude({0.15, 3.45}),
              -2.5 * std::log10(std::pow(10.0, -0.06) + std::pow(10.0, -1.38)), 1e-12);
  EXPECT_NEAR(CombinedMagnitude({4.0}), 4.0, 1e-12);
  // Two stars 1" apart, the second 2.5 mag (10x) fainter: the centroid lies 1/11 of the way.
  const Vec3 a = Unit(100.0, 30.0);
  const Vec3 b = Offset(a, 1000.0, 0.0);
  const Vec3 c = FluxWeightedPhotocentre({a, b}, {3.0, 5.5});
  EXPECT_NEAR(AngleMas(a, c), 1000.0 / 11.0, 1e-3);
  EXPECT_NEAR(AngleMas(b, c), 10000.0 / 11.0, 1e-3);
  EXPECT_NEAR(c.norm(), 1.0, 1e-15);
}

TEST(MergeComponents, ClosePairBecomesOneRecordAtThePhotocentre) {
  // Arcturus-like: V 0.15 and 3.45, 0.24" apart; the HIP has no other source record.
  const Vec3 a = Unit(213.9153, 19.1824);
  const Vec3 b = Offset(a, -80.0, -226.0);
  CatalogStar bright = StarRecord(69673, 1, a, 0.15);
  bright.flags = kStarFlagComponent | kStarFlagSharedHip;
  CatalogStar faint = StarRecord(69673, 2, b, 3.45);
  faint.flags = kStarFlagComponent | kStarFlagSharedHip | kStarFlagSecondary;
  faint.b_v = 0.004;  // Stellarium's placeholder colour of many companions
  const MergeResult m = MergeComponents({AsStored(faint), AsStored(bright)}, {{69673, 2}}, {});
  ASSERT_EQ(m.stars.size(), 1u);
  const CatalogStar& s = m.stars[0];
  EXPECT_EQ(s.component, 1u);
  EXPECT_NEAR(s.v_mag, 0.10, 1e-12);  // 0.0992 rounded to 0.01
  EXPECT_LT(AngleMas(s.UnitVectorIcrs(), FluxWeightedPhotocentre({a, b}, {0.15, 3.45})), 1e-6);
  const double f = std::pow(10.0, -0.4 * (3.45 - 0.15));  // flux ratio
  EXPECT_NEAR(AngleMas(s.UnitVectorIcrs(), a), std::hypot(80.0, 226.0) * f / (1.0 + f), 0.01);
  EXPECT_EQ(s.b_v, bright.b_v);  // the brightest's colour
  EXPECT_EQ(s.pm_ra_cosdec_mas_per_yr, -1093.39);
  EXPECT_EQ(s.parallax_mas, 88.85);
  EXPECT_EQ(s.flags, kStarFlagComponent | kStarFlagMergedComponents);
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_EQ(m.groups[0].outcome, GroupOutcome::kMerged);
  EXPECT_EQ(m.groups[0].records, 2u);
  EXPECT_NEAR(m.groups[0].shift_mas, AngleMas(s.UnitVectorIcrs(), a), 1e-6);
  EXPECT_FALSE(m.groups[0].motion_differs);
}

TEST(MergeComponents, WideGroupsStayApartWithConsistentFlags) {
  const Vec3 a = Unit(10.0, -40.0);
  // A pair 3" apart (equal: each 1.5" from the photocentre) and a single star.
  const std::vector<ComponentRecord> in = {AsStored(StarRecord(7, 1, a, 5.0)),
                                           AsStored(StarRecord(7, 2, Offset(a, 3000.0, 0.0), 5.0)),
                                           AsStored(StarRecord(8, 0, Unit(11.0, -40.0), 6.0))};
  MergeParams params;
  params.radius_arcsec = 1.49;
  const MergeResult apart = MergeComponents(in, {{7, 2}, {8, 1}}, params);
  ASSERT_EQ(apart.stars.size(), 3u);
  EXPECT_EQ(apart.stars[0].flags, kStarFlagComponent | kStarFlagSharedHip);
  EXPECT_EQ(apart.stars[1].flags, kStarFlagComponent | kStarFlagSharedHip | kStarFlagSecondary);
  EXPECT_EQ(apart.stars[2].flags, 0u);
  ASSERT_EQ(apart.groups.size(), 1u);  // only HIP numbers with several records
  EXPECT_EQ(apart.groups[0].outcome, GroupOutcome::kTooWide);
  EXPECT_NEAR(apart.groups[0].spread_arcsec, 1.5, 1e-6);
  // The radius is sharp; 0 merges nothing.
  params.radius_arcsec = 1.51;
  EXPECT_EQ(MergeComponents(in, {{7, 2}, {8, 1}}, params).stars.size(), 2u);
  params.radius_arcsec = 0.0;
  const CatalogStar same = StarRecord(9, 1, a, 5.0);
  EXPECT_EQ(MergeComponents({AsStored(same), AsStored(StarRecord(9, 2, a, 5.0))}, {}, params)
                .stars.size(),
            2u);
}

TEST(MergeComponents, AllRecordsMustBeWithinTheRadius) {
  // A triple: two 0.3" apart, a third 20" away. The photocentre is ~6.5" from the close pair,
  // so nothing is merged (groups are merged whole, not in parts).
  const Vec3 a = Unit(200.0, 10.0);
  const MergeResult m = MergeComponents(
      {AsStored(StarRecord(5, 1, a, 5.0)), AsStored(StarRecord(5, 2, Offset(a, 300.0, 0.0), 5.5)),
       AsStored(StarRecord(5, 3, Offset(a, 0.0, 20000.0), 5.2))},
      {{5, 3}}, {});
  EXPECT_EQ(m.stars.size(), 3u);
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_EQ(m.groups[0].outcome, GroupOutcome::kTooWide);
}

TEST(MergeComponents, SourceRecordsBeyondTheLimitKeepTheSharedHipFlag) {
  // Two records within the limit and a third fainter one only in the source (3 in all).
  const Vec3 a = Unit(50.0, 60.0);
  const MergeResult m = MergeComponents({AsStored(StarRecord(3, 0, a, 6.0)),
                                         AsStored(StarRecord(3, 1, Offset(a, 100.0, 100.0), 7.0))},
                                        {{3, 3}}, {});
  ASSERT_EQ(m.stars.size(), 1u);
  EXPECT_EQ(m.stars[0].component, 0u);
  EXPECT_EQ(m.stars[0].flags, kStarFlagSharedHip | kStarFlagMergedComponents);
  EXPECT_NEAR(m.stars[0].v_mag, 5.64, 1e-12);  // 5.636 rounded
}

TEST(MergeComponents, DifferentMotionsAreReported) {
  const Vec3 a = Unit(50.0, 60.0);
  CatalogStar other = StarRecord(3, 2, Offset(a, 100.0, 0.0), 7.0);
  other.pm_dec_mas_per_yr += 1.0;
  const MergeResult m =
      MergeComponents({AsStored(StarRecord(3, 1, a, 6.0)), AsStored(other)}, {{3, 2}}, {});
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_TRUE(m.groups[0].motion_differs);
  ASSERT_EQ(m.stars.size(), 1u);
  EXPECT_EQ(m.stars[0].pm_dec_mas_per_yr, -2000.06);  // the brightest's
}

// A partly corrected group: the epoch check moved the bright component from its stored
// (J1991.25) position by the motion over 8.75 yr but could not test the faint one. The faint
// one is carried the same way before the group is judged and averaged.
TEST(MergeComponents, UncorrectedComponentsAreCarriedWithTheCorrectedOne) {
  const Vec3 stored_a = Unit(250.3215, 31.6027);          // zeta Her-like: 5" of motion in 8.75 yr
  const Vec3 stored_b = Offset(stored_a, 1500.0, 500.0);  // 1.58" away, stored consistently
  const Vec3 corrected_a = Offset(stored_a, -461.52 * 8.75, 342.28 * 8.75);
  ComponentRecord a = AsStored(StarRecord(81693, 1, corrected_a, 2.85));
  a.source_icrs = stored_a;
  a.star.flags |= kStarFlagEpochCorrected;
  const ComponentRecord b = AsStored(StarRecord(81693, 2, stored_b, 5.3));
  const MergeResult m = MergeComponents({a, b}, {{81693, 2}}, {});
  ASSERT_EQ(m.groups.size(), 1u);
  const GroupReport& g = m.groups[0];
  EXPECT_EQ(g.outcome, GroupOutcome::kMerged);
  EXPECT_EQ(g.corrected, 1u);
  EXPECT_EQ(g.carried, 1u);
  EXPECT_GT(g.uncarried_spread_arcsec, 4.0);  // as the epoch check left them: 5" apart
  EXPECT_LT(g.spread_arcsec, 1.5);
  ASSERT_EQ(m.stars.size(), 1u);
  const CatalogStar& s = m.stars[0];
  EXPECT_EQ(s.flags, kStarFlagComponent | kStarFlagEpochCorrected | kStarFlagMergedComponents);
  // The photocentre of the corrected pair: the stored one moved with the bright component.
  const Vec3 carried_b = Offset(corrected_a, 1500.0, 500.0);
  EXPECT_LT(
      AngleMas(s.UnitVectorIcrs(), FluxWeightedPhotocentre({corrected_a, carried_b}, {2.85, 5.3})),
      0.5);
  // A corrected group that is wide once carried stays apart, as the epoch check left it.
  ComponentRecord far_b = AsStored(StarRecord(81693, 2, Offset(stored_a, 4000.0, 0.0), 5.3));
  far_b.star = StarRecord(81693, 2, Offset(corrected_a, 1000.0, 0.0), 5.3);  // close as written
  const MergeResult apart = MergeComponents({a, far_b}, {{81693, 2}}, {});
  ASSERT_EQ(apart.stars.size(), 2u);
  EXPECT_EQ(apart.groups[0].outcome, GroupOutcome::kTooWide);
  EXPECT_EQ(apart.groups[0].carried, 0u);
  EXPECT_LT(AngleMas(apart.stars[1].UnitVectorIcrs(), Offset(corrected_a, 1000.0, 0.0)), 1e-3);
}

}  // namespace
}  // namespace astrodeck::tools
