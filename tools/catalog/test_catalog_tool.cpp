// The catalog tool's readers for Debian's kstars-data files and its epoch check, on synthetic
// data (the packages are not needed). The committed catalog itself is tested in
// tests/io/test_catalog_file.cpp.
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
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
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

}  // namespace
}  // namespace astrodeck::tools
