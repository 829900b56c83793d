// astrodeck-make-catalog: builds data/hipparcos_nav_v75.csv from the Hipparcos-based star
// files of Debian's stellarium-data package, with the epoch of each position checked (and
// corrected where it is ~J1991.25) against Debian's kstars-data files, and with the close
// component records of a HIP number merged into one photocentre record (merge_components.hpp).
// See docs/catalog.md.
//
//   apt-get install stellarium-data
//   apt-get download kstars-data && dpkg -x kstars-data_*.deb /tmp/kstars-data
//   build/tools/catalog/astrodeck-make-catalog
//       --stellarium-dir /usr/share/stellarium/stars/default
//       --kstars-dir /tmp/kstars-data/usr/share/kstars --out data/hipparcos_nav_v75.csv
//   (one command line)
//
// Output is deterministic (sorted by HIP and component, no time stamp): regenerating from the
// same package version gives the same bytes.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/format.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "epoch_check.hpp"
#include "kstars_stars.hpp"
#include "merge_components.hpp"
#include "stellarium_stars.hpp"

namespace {

using astrodeck::CatalogStar;
using astrodeck::StarCatalog;
using astrodeck::tools::CorrectionSource;
using astrodeck::tools::EpochVerdict;
using astrodeck::tools::GroupOutcome;
using astrodeck::tools::GroupReport;
using astrodeck::tools::ProperMotion;
using astrodeck::tools::StellariumFile;
using astrodeck::tools::StellariumStar;

constexpr const char* kUsage =
    "usage: astrodeck-make-catalog --stellarium-dir DIR --kstars-dir KDIR --out FILE\n"
    "                              [--mag-limit V] [--merge-arcsec R] [--list-corrections]\n"
    "                              [--list-merges]\n"
    "\n"
    "Reads DIR/stars_L_0v0_8.cat (L = 0, 1, 2 ...: each file whose magnitude range starts at\n"
    "or below the limit) and DIR/hip_pm.dat, checks the epoch of every position against\n"
    "KDIR/stars.dat and corrects the stale ones with KDIR/namedstars.dat and\n"
    "KDIR/unnamedstars.dat, and writes the HIP stars with V <= limit (default 7.5) to FILE as\n"
    "the astrodeck catalog CSV (see docs/catalog.md).\n"
    "DIR is /usr/share/stellarium/stars/default after `apt-get install stellarium-data`;\n"
    "KDIR is usr/share/kstars of the unpacked kstars-data package (or /usr/share/kstars).\n"
    "The records of a HIP number that all lie within R arcsec (default 2) of their flux-weighted\n"
    "photocentre become one record there, with the combined magnitude (R = 0: no merging).\n"
    "--list-corrections prints one line per corrected star, --list-merges one per HIP number\n"
    "with several records.\n";

bool FileExists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// The installed version of a Debian package from dpkg's status file, or "" when not installed.
std::string PackageVersion(const std::string& package) {
  std::ifstream in("/var/lib/dpkg/status");
  std::string line;
  bool in_package = false;
  while (std::getline(in, line)) {
    if (line.rfind("Package: ", 0) == 0) in_package = line == "Package: " + package;
    if (in_package && line.rfind("Version: ", 0) == 0) return line.substr(9);
  }
  return "";
}

std::string Basename(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Per-V-bin counts of the epoch check. Bins (lo, hi]; the first is V <= 2.
constexpr double kBinEdges[] = {2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 7.5};
constexpr std::size_t kBins = sizeof(kBinEdges) / sizeof(kBinEdges[0]) + 1;  // + fainter
std::size_t BinOf(double v_mag) {
  for (std::size_t i = 0; i + 1 < kBins; ++i) {
    if (v_mag <= kBinEdges[i] + 1e-9) return i;
  }
  return kBins - 1;
}
std::string BinName(std::size_t i) {
  if (i == 0) return "<= 2";
  if (i + 1 == kBins) return "> 7.5";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g-%g", kBinEdges[i - 1], kBinEdges[i]);
  return buffer;
}

struct EpochStats {
  // [verdict][bin], verdicts in EpochVerdict order plus one for "not checked" (no motion).
  std::size_t verdicts[6][kBins] = {};
  std::size_t sources[4][kBins] = {};
};

// Counts of the component merge, per V bin of the merged record.
constexpr double kSpreadLimitsArcsec[] = {0.5, 1.0, 2.0, 5.0, 10.0, 56.5};
constexpr std::size_t kSpreadLimits = sizeof(kSpreadLimitsArcsec) / sizeof(kSpreadLimitsArcsec[0]);
struct MergeStats {
  std::size_t groups[kBins] = {};   // merged groups
  std::size_t records[kBins] = {};  // source records in them
  std::size_t merged_groups = 0;
  std::size_t merged_records = 0;
  std::size_t groups_within[kSpreadLimits] = {};  // any outcome, by spread
  std::size_t partly_corrected = 0;
  std::size_t partly_corrected_merged = 0;
  std::size_t carried = 0;
  std::size_t merged_only_when_carried = 0;
  std::size_t apart_only_when_carried = 0;
  std::size_t motion_differs = 0;
};

std::string Hex64(std::uint64_t value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(value));
  return buffer;
}

struct Options {
  std::string stellarium_dir;
  std::string kstars_dir;
  std::string out;
  bool list_corrections = false;
  bool list_merges = false;
  double mag_limit = 7.5;
  double merge_arcsec = 2.0;
  std::string command_line;
};

bool ParseOptions(int argc, char** argv, Options* options) {
  std::ostringstream command;
  command << "astrodeck-make-catalog";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "astrodeck-make-catalog: %s needs a value\n%s", arg.c_str(), kUsage);
        return false;
      }
      *out = argv[++i];
      return true;
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (arg == "--stellarium-dir") {
      if (!value(&options->stellarium_dir)) return false;
      command << " --stellarium-dir " << options->stellarium_dir;
    } else if (arg == "--kstars-dir") {
      if (!value(&options->kstars_dir)) return false;
      command << " --kstars-dir " << options->kstars_dir;
    } else if (arg == "--list-corrections") {
      options->list_corrections = true;
    } else if (arg == "--list-merges") {
      options->list_merges = true;
    } else if (arg == "--out") {
      if (!value(&options->out)) return false;
      command << " --out " << options->out;
    } else if (arg == "--mag-limit") {
      std::string text;
      if (!value(&text)) return false;
      char* end = nullptr;
      options->mag_limit = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !(options->mag_limit >= -2.0) ||
          !(options->mag_limit <= 9.0)) {
        std::fprintf(stderr,
                     "astrodeck-make-catalog: --mag-limit: bad value \"%s\" (allowed "
                     "[-2, 9]: the type-0 files end at V 9)\n",
                     text.c_str());
        return false;
      }
      command << " --mag-limit " << text;
    } else if (arg == "--merge-arcsec") {
      std::string text;
      if (!value(&text)) return false;
      char* end = nullptr;
      options->merge_arcsec = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !(options->merge_arcsec >= 0.0) ||
          !(options->merge_arcsec <= 60.0)) {
        std::fprintf(stderr,
                     "astrodeck-make-catalog: --merge-arcsec: bad value \"%s\" (allowed [0, 60] "
                     "arcsec)\n",
                     text.c_str());
        return false;
      }
      command << " --merge-arcsec " << text;
    } else {
      std::fprintf(stderr, "astrodeck-make-catalog: unknown argument \"%s\"\n%s", arg.c_str(),
                   kUsage);
      return false;
    }
  }
  if (options->stellarium_dir.empty() || options->kstars_dir.empty() || options->out.empty()) {
    std::fprintf(
        stderr, "astrodeck-make-catalog: --stellarium-dir, --kstars-dir and --out are required\n%s",
        kUsage);
    return false;
  }
  options->command_line = command.str();
  return true;
}

// Everything read from the source packages.
struct Sources {
  std::vector<StellariumFile> files;
  std::unordered_map<std::uint32_t, ProperMotion> proper_motions;
  astrodeck::tools::KStarsTextFile kstars_text;
  std::vector<astrodeck::tools::KStarsBinaryFile> kstars_binary = std::vector<astrodeck::tools::KStarsBinaryFile>(2);
  std::vector<astrodeck::tools::KStarsBinaryStar> binary_stars;  // of both binary files
};

// 1. Reads Stellarium's star files (down to the limit), its proper motions and KStars'
// files. False with the message printed.
bool ReadSources(const Options& options, int limit_millimag, Sources* sources) {
  for (int level = 0; level <= 7; ++level) {
    const std::string path =
        options.stellarium_dir + "/stars_" + std::to_string(level) + "_0v0_8.cat";
    if (!FileExists(path)) {
      if (level <= 1) {
        std::fprintf(stderr, "astrodeck-make-catalog: %s: missing (install stellarium-data)\n",
                     path.c_str());
        return false;
      }
      break;
    }
    StellariumFile file;
    std::string error;
    if (!astrodeck::tools::ReadStellariumFile(path, level, &file, &error)) {
      std::fprintf(stderr, "astrodeck-make-catalog: %s\n", error.c_str());
      return false;
    }
    const bool needed = file.header.mag_min_millimag <= limit_millimag;
    std::printf("read %s: level %d, V from %.2f, %zu stars%s\n", path.c_str(), level,
                file.header.mag_min_millimag / 1000.0, file.stars.size(),
                needed ? "" : " (all fainter than the limit: not used)");
    if (!needed) break;
    sources->files.push_back(std::move(file));
  }

  const std::string pm_path = options.stellarium_dir + "/hip_pm.dat";
  {
    std::string error;
    if (!astrodeck::tools::ReadProperMotionTable(pm_path, &sources->proper_motions, &error)) {
      std::fprintf(stderr, "astrodeck-make-catalog: %s\n", error.c_str());
      return false;
    }
  }
  std::printf("read %s: %zu proper motions\n", pm_path.c_str(), sources->proper_motions.size());

  // KStars' files: the J2000.0 reference for the epoch check and the finer binary positions.
  {
    std::string error;
    const std::string base = options.kstars_dir + "/";
    if (!astrodeck::tools::ReadKStarsTextFile(base + "stars.dat", &sources->kstars_text, &error) ||
        !astrodeck::tools::ReadKStarsBinaryFile(base + "namedstars.dat", &sources->kstars_binary[0],
                                                &error) ||
        !astrodeck::tools::ReadKStarsBinaryFile(base + "unnamedstars.dat", &sources->kstars_binary[1],
                                                &error)) {
      std::fprintf(stderr,
                   "astrodeck-make-catalog: %s (unpack Debian's kstars-data, see "
                   "docs/catalog.md)\n",
                   error.c_str());
      return false;
    }
  }
  std::printf("read %s: %zu stars (%zu declinations printed with seconds \"00.0\")\n",
              sources->kstars_text.path.c_str(), sources->kstars_text.stars.size(),
              sources->kstars_text.rolled_declinations);
  for (const auto& file : sources->kstars_binary) {
    std::printf("read %s: %zu stars, HTM level %d, V to %.2f\n", file.path.c_str(),
                file.stars.size(), file.htm_level, file.faint_v_mag);
    sources->binary_stars.insert(sources->binary_stars.end(), file.stars.begin(), file.stars.end());
  }
  return true;
}

// The HIP records within the limit, epoch-checked (and corrected), before merging.
struct Records {
  std::vector<astrodeck::tools::ComponentRecord> records;
  std::unordered_map<std::uint32_t, int> records_per_hip;  // over every file read, any V
  EpochStats epoch;
  std::size_t corrected_records = 0;
  std::size_t non_hip = 0;
  std::size_t too_faint = 0;
};

// A Stellarium record as a catalog star: position, V, B-V, parallax and the proper motion
// (hip_pm.dat's, else the file's approximate one, flagged).
CatalogStar StarOf(const StellariumStar& s, const std::unordered_map<std::uint32_t, ProperMotion>& proper_motions) {
  CatalogStar star;
  star.hip = s.hip;
  star.component = s.component;
  star.ra_rad = astrodeck::WrapTwoPi(std::atan2(s.unit_icrs.y(), s.unit_icrs.x()));
  star.dec_rad = std::atan2(s.unit_icrs.z(), std::hypot(s.unit_icrs.x(), s.unit_icrs.y()));
  star.v_mag = s.v_millimag / 1000.0;
  star.b_v = s.b_v;
  star.parallax_mas = s.parallax_mas > 0.0 ? s.parallax_mas : 0.0;
  if (s.parallax_mas <= 0.0) star.flags |= astrodeck::kStarFlagNoParallax;
  const auto pm = proper_motions.find(s.hip);
  if (pm != proper_motions.end()) {
    star.pm_ra_cosdec_mas_per_yr = pm->second.pm_ra_cosdec_mas_per_yr;
    star.pm_dec_mas_per_yr = pm->second.pm_dec_mas_per_yr;
  } else {
    star.pm_ra_cosdec_mas_per_yr = s.approx_pm_ra_cosdec_mas_per_yr;
    star.pm_dec_mas_per_yr = s.approx_pm_dec_mas_per_yr;
    star.flags |= astrodeck::kStarFlagNoProperMotion;
  }
  // The multiplicity flags are set after merging (MergeComponents).
  return star;
}

// Epoch check (docs/catalog.md): needs the motion, so not for stars without one. A stale
// position is replaced by the corrected one.
void CheckEpoch(const astrodeck::tools::KStarsReference& reference, const StellariumStar& s, const Options& options,
                CatalogStar* star, Records* out) {
  const std::size_t bin = BinOf(star->v_mag);
  if (star->Has(astrodeck::kStarFlagNoProperMotion)) {
    ++out->epoch.verdicts[5][bin];
    return;
  }
  astrodeck::tools::EpochInput input;
  input.unit_icrs = s.unit_icrs;
  input.v_mag = star->v_mag;
  input.pm_ra_cosdec_mas_per_yr = star->pm_ra_cosdec_mas_per_yr;
  input.pm_dec_mas_per_yr = star->pm_dec_mas_per_yr;
  input.parallax_mas = star->parallax_mas;
  const astrodeck::tools::EpochResult r = reference.Check(input);
  ++out->epoch.verdicts[static_cast<int>(r.verdict)][bin];
  if (r.verdict != EpochVerdict::kStale) return;
  ++out->epoch.sources[static_cast<int>(r.source)][bin];
  const astrodeck::Vec3& u = r.corrected_icrs;
  const astrodeck::Vec3 before = star->UnitVectorIcrs();
  star->ra_rad = astrodeck::WrapTwoPi(std::atan2(u.y(), u.x()));
  star->dec_rad = std::atan2(u.z(), std::hypot(u.x(), u.y()));
  star->flags |= astrodeck::kStarFlagEpochCorrected;
  ++out->corrected_records;
  if (options.list_corrections) {
    const char* source_names[] = {"none", "kstars-j1991", "kstars-j2000", "stellarium"};
    std::printf(
        "corrected HIP %u component %u V %.2f: moved %.0f mas (%s; stars.dat "
        "line %d, fit J2000 %.2f, fit stale %.2f)\n",
        star->hip, star->component, star->v_mag,
        std::atan2(before.cross(u).norm(), before.dot(u)) * astrodeck::kRadToArcsec * 1e3,
        source_names[static_cast<int>(r.source)], r.text_line, r.fit_j2000, r.fit_stale);
  }
}

// 2. Every HIP record within the limit as a catalog star, epoch-checked.
Records BuildRecords(const Sources& sources, const Options& options, int limit_millimag) {
  Records out;
  for (const StellariumFile& file : sources.files) {
    for (const StellariumStar& s : file.stars) {
      if (s.hip != 0) ++out.records_per_hip[s.hip];
    }
  }
  const astrodeck::tools::KStarsReference reference(sources.kstars_text.stars, sources.binary_stars);
  for (const StellariumFile& file : sources.files) {
    for (const StellariumStar& s : file.stars) {
      if (s.hip == 0) {
        ++out.non_hip;
        continue;
      }
      if (s.v_millimag > limit_millimag) {
        ++out.too_faint;
        continue;
      }
      CatalogStar star = StarOf(s, sources.proper_motions);
      astrodeck::tools::ComponentRecord record;
      record.source_icrs = s.unit_icrs;
      CheckEpoch(reference, s, options, &star, &out);
      record.star = star;
      out.records.push_back(record);
    }
  }
  return out;
}

// 3. Merge statistics: per V bin of the merged record, and by the spread of every group.
MergeStats MergeStatistics(const std::vector<GroupReport>& groups, const Options& options) {
  MergeStats merge;
  for (const GroupReport& g : groups) {
    const bool partly_corrected = g.corrected > 0 && g.corrected < g.records;
    if (partly_corrected) ++merge.partly_corrected;
    if (g.motion_differs) ++merge.motion_differs;
    for (std::size_t r = 0; r < kSpreadLimits; ++r) {
      if (g.spread_arcsec <= kSpreadLimitsArcsec[r]) ++merge.groups_within[r];
    }
    if (g.outcome != GroupOutcome::kMerged) {
      if (partly_corrected && options.merge_arcsec > 0.0 &&
          g.uncarried_spread_arcsec <= options.merge_arcsec) {
        ++merge.apart_only_when_carried;
      }
      continue;
    }
    const std::size_t bin = BinOf(std::round(g.v_combined * 100.0) / 100.0);
    ++merge.groups[bin];
    merge.records[bin] += g.records;
    ++merge.merged_groups;
    merge.merged_records += g.records;
    if (partly_corrected) {
      ++merge.partly_corrected_merged;
      merge.carried += g.carried;
      if (g.uncarried_spread_arcsec > options.merge_arcsec) ++merge.merged_only_when_carried;
    }
  }
  return merge;
}

void ListMerges(const std::vector<GroupReport>& groups) {
  const char* outcome_names[] = {"merged", "too wide: kept apart"};
  for (const GroupReport& g : groups) {
    std::printf(
        "group HIP %u: %zu records, V %.2f -> %.3f, spread %.3f\" (uncarried %.3f\"), brightest "
        "to photocentre %.1f mas, %zu corrected, %zu carried%s: %s\n",
        g.hip, g.records, g.v_brightest, g.v_combined, g.spread_arcsec, g.uncarried_spread_arcsec,
        g.shift_mas, g.corrected, g.carried, g.motion_differs ? ", motions differ" : "",
        outcome_names[static_cast<int>(g.outcome)]);
  }
}

// What the header needs besides the sources and options.
struct HeaderFacts {
  std::size_t catalog_size = 0;
  std::size_t hip_numbers = 0;
  std::size_t input_records = 0;
  std::size_t kept_apart = 0;
  std::size_t corrected_by_source[4] = {};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> corrected;  // (hip, component), sorted
};

// 4. The catalog file's header: provenance, regeneration, columns, and what was changed.
std::string CatalogHeader(const Sources& sources, const Options& options, const MergeStats& merge,
                          const HeaderFacts& facts) {
  const std::string stellarium_version = PackageVersion("stellarium-data");
  const std::string kstars_version = PackageVersion("kstars-data");
  std::ostringstream header;
  header << "astrodeck star catalog: Hipparcos stars with V <= " << astrodeck::FormatFixed(options.mag_limit, 2)
         << " for star identification and attitude\n"
         << "source: Debian package stellarium-data "
         << (stellarium_version.empty() ? "(version unknown: not installed)" : stellarium_version)
         << " (Stellarium's Hipparcos-based star files):\n";
  for (const StellariumFile& file : sources.files) {
    header << "  " << Basename(file.path) << " (" << file.size_bytes << " bytes, "
           << file.stars.size() << " stars from V " << astrodeck::FormatFixed(file.header.mag_min_millimag / 1e3, 2)
           << "): positions, V, B-V, parallax, component index\n";
  }
  header << "  hip_pm.dat (" << sources.proper_motions.size()
         << " stars): proper motions (van Leeuwen 2007 for the bright stars, see docs/catalog.md)\n"
         << "epoch check: Debian package kstars-data "
         << (kstars_version.empty() ? "(files unpacked from the .deb, named by size and FNV-1a 64)"
                                    : kstars_version)
         << ":\n"
         << "  " << Basename(sources.kstars_text.path) << " (" << sources.kstars_text.size_bytes
         << " bytes, fnv1a64 " << Hex64(sources.kstars_text.fnv1a64) << ", " << sources.kstars_text.stars.size()
         << " stars): J2000.0 reference positions (0.01 s, 0.1\")\n";
  for (const auto& file : sources.kstars_binary) {
    header << "  " << Basename(file.path) << " (" << file.size_bytes << " bytes, fnv1a64 "
           << Hex64(file.fnv1a64) << ", " << file.stars.size()
           << " stars): positions of the corrected stars (1e-6 h, 1e-5 deg)\n";
  }
  header
      << "regenerate (from the repository root, see docs/catalog.md): apt-get install "
         "stellarium-data && apt-get download kstars-data && dpkg -x kstars-data_*.deb "
         "/tmp/kstars-data && build/tools/catalog/"
      << options.command_line << "\n"
      << "stars: " << facts.catalog_size << " records (" << facts.hip_numbers
      << " HIP numbers in the files read; records of other HIP numbers are fainter than the "
         "limit)\n"
      << "  = " << facts.input_records << " source records with V <= " << astrodeck::FormatFixed(options.mag_limit, 2)
      << " minus " << merge.merged_records - merge.merged_groups << " merged into others (below)\n"
      << "columns:\n"
      << "  hip: Hipparcos number\n"
      << "  component: component index of a multiple star in the source, 0 = single (merged\n"
      << "             records: the lowest index of their components)\n"
      << "  ra_deg, dec_deg: ICRS right ascension and declination, epoch J2000.0, degrees\n"
      << "  pm_ra_cosdec_mas_per_yr: mu_alpha* = mu_alpha cos(dec), mas/yr\n"
      << "  pm_dec_mas_per_yr: mu_delta, mas/yr\n"
      << "  parallax_mas: mas (0 when the source has none)\n"
      << "  v_mag: Johnson V, magnitudes, in the source's 0.05 mag steps (merged records: the\n"
      << "         combined magnitude, rounded to 0.01)\n"
      << "  b_v: B-V, magnitudes, in the source's 4/127 mag steps (merged: the brightest's)\n"
      << "  flags: bit set: 1 component != 0, 2 the HIP number has a source record (any V) that\n"
      << "         is not in this record, 4 not the brightest record of its HIP, 8 HIP not in\n"
      << "         hip_pm.dat (proper motion from the binary, position of unknown accuracy),\n"
      << "         16 no parallax, 32 position epoch-corrected (below), 64 merged components\n"
      << "         (below)\n"
      << "caveat: positions are Stellarium's (the epoch-corrected ones KStars'), not re-derived\n"
      << "        from Hipparcos; see docs/catalog.md (\"Accuracy\") for the measured differences\n"
      << "merged components (flag 64): " << merge.merged_groups << " HIP numbers whose "
      << merge.merged_records << " records all lie within " << astrodeck::FormatFixed(options.merge_arcsec, 2)
      << "\" of their\n"
      << "  flux-weighted photocentre are one record each: position = the photocentre (unit\n"
      << "  vectors weighted 10^(-0.4 V), J2000.0), V = -2.5 log10(sum 10^(-0.4 V_i)),\n"
      << "  B-V, motion and parallax of the brightest (a HIP number's motions and parallaxes\n"
      << "  agree),"
      << " component = the lowest index; " << facts.kept_apart
      << " HIP numbers keep several records (farther apart)\n"
      << "epoch-corrected: " << facts.corrected.size()
      << " records whose Stellarium position was of epoch ~J1991.25 (detected with stars.dat)\n"
      << "  now hold a J2000.0 position: " << facts.corrected_by_source[1]
      << " KStars binary J1991.25 positions carried to J2000.0 with hip_pm.dat (eraPmsafe), "
      << facts.corrected_by_source[2] << " KStars binary J2000.0 positions, " << facts.corrected_by_source[3]
      << " Stellarium positions carried 8.75 yr;\n"
      << "  " << merge.partly_corrected_merged
      << " are merged records: their other components were carried with the corrected one\n"
      << "  (flag 32; the records, as hip:component, follow)";
  std::string line = "\n ";
  for (const auto& [hip, component] : facts.corrected) {
    const std::string item = " " + std::to_string(hip) + ":" + std::to_string(component);
    if (line.size() + item.size() > 92) {
      header << line;
      line = "\n ";
    }
    line += item;
  }
  if (line.size() > 2) header << line;

  return header.str();
}

// 5. What was done, on stdout.
void PrintSummary(const Options& options, const Records& records, const MergeStats& merge, const HeaderFacts& facts,
                  const std::vector<GroupReport>& groups, const StarCatalog& catalog) {
  const EpochStats& epoch = records.epoch;
  const std::size_t* corrected_by_source = facts.corrected_by_source;
  const std::size_t kept_apart = facts.kept_apart;
  std::map<std::uint32_t, std::size_t> flag_counts;
  for (const CatalogStar& s : catalog) {
    for (std::uint32_t bit = 1; bit <= astrodeck::kStarFlagsKnown; bit <<= 1) {
      if (s.flags & bit) ++flag_counts[bit];
    }
  }
  std::printf(
      "epoch check per V bin (checked stars; stale ones corrected):\n"
      "  %-6s %7s %7s %9s %7s %12s %8s %10s\n",
      "V", "J2000", "stale", "undecided", "neither", "no-reference", "no-pm", "records");
  for (std::size_t b = 0; b < kBins; ++b) {
    std::size_t total = 0;
    for (int v = 0; v < 6; ++v) total += epoch.verdicts[v][b];
    if (total == 0) continue;
    std::printf("  %-6s %7zu %7zu %9zu %7zu %12zu %8zu %10zu\n", BinName(b).c_str(),
                epoch.verdicts[static_cast<int>(EpochVerdict::kJ2000)][b],
                epoch.verdicts[static_cast<int>(EpochVerdict::kStale)][b],
                epoch.verdicts[static_cast<int>(EpochVerdict::kUndecided)][b],
                epoch.verdicts[static_cast<int>(EpochVerdict::kInconsistent)][b],
                epoch.verdicts[static_cast<int>(EpochVerdict::kNoReference)][b],
                epoch.verdicts[5][b], total);
  }
  std::printf(
      "corrected %zu records: %zu from KStars J1991.25 positions, %zu from KStars "
      "J2000.0 positions, %zu from Stellarium's own\n",
      records.corrected_records, corrected_by_source[1], corrected_by_source[2], corrected_by_source[3]);
  std::printf(
      "HIP numbers with several records: %zu; largest distance of a record from the "
      "group's photocentre:\n ",
      groups.size());
  for (std::size_t r = 0; r < kSpreadLimits; ++r) {
    std::printf(" <= %g\": %zu%s", kSpreadLimitsArcsec[r], merge.groups_within[r],
                r + 1 < kSpreadLimits ? "," : "\n");
  }
  std::printf("merged within %.2f\" per V bin (of the merged record): groups / records\n",
              options.merge_arcsec);
  for (std::size_t b = 0; b < kBins; ++b) {
    if (merge.groups[b] == 0) continue;
    std::printf("  %-6s %5zu / %5zu\n", BinName(b).c_str(), merge.groups[b], merge.records[b]);
  }
  std::printf("merged %zu groups of %zu records into %zu records (-%zu); %zu groups kept apart\n",
              merge.merged_groups, merge.merged_records, merge.merged_groups,
              merge.merged_records - merge.merged_groups, kept_apart);
  std::printf(
      "partly epoch-corrected groups: %zu; merged %zu (%zu uncorrected records carried), kept "
      "apart %zu;\n  %zu merged only because carried, %zu kept apart only because carried\n",
      merge.partly_corrected, merge.partly_corrected_merged, merge.carried,
      merge.partly_corrected - merge.partly_corrected_merged, merge.merged_only_when_carried,
      merge.apart_only_when_carried);
  if (merge.motion_differs > 0) {
    std::printf(
        "warning: %zu groups have records with different motions or parallaxes (the "
        "brightest's are used)\n",
        merge.motion_differs);
  }
  std::printf("skipped %zu non-HIP records and %zu HIP records fainter than V %.2f\n", records.non_hip,
              records.too_faint, options.mag_limit);
  std::printf(
      "wrote %s: %zu stars; flags: component %zu, shared HIP %zu, secondary %zu, "
      "not in hip_pm %zu, no parallax %zu, epoch-corrected %zu, merged %zu\n",
      options.out.c_str(), catalog.size(), flag_counts[astrodeck::kStarFlagComponent],
      flag_counts[astrodeck::kStarFlagSharedHip], flag_counts[astrodeck::kStarFlagSecondary],
      flag_counts[astrodeck::kStarFlagNoProperMotion], flag_counts[astrodeck::kStarFlagNoParallax],
      flag_counts[astrodeck::kStarFlagEpochCorrected],
      flag_counts[astrodeck::kStarFlagMergedComponents]);
}

int Run(const Options& options) {
  const int limit_millimag = static_cast<int>(std::lround(options.mag_limit * 1000.0));
  Sources sources;
  if (!ReadSources(options, limit_millimag, &sources)) return 1;
  Records records = BuildRecords(sources, options, limit_millimag);
  HeaderFacts facts;
  facts.input_records = records.records.size();
  facts.hip_numbers = records.records_per_hip.size();

  // Merge close components (docs/catalog.md, "Merged components"); this also sets the
  // multiplicity flags of every record and sorts by HIP and component.
  astrodeck::tools::MergeParams merge_params;
  merge_params.radius_arcsec = options.merge_arcsec;
  astrodeck::tools::MergeResult merged =
      astrodeck::tools::MergeComponents(std::move(records.records), records.records_per_hip, merge_params);
  const StarCatalog catalog(std::move(merged.stars));
  const std::vector<GroupReport>& groups = merged.groups;
  if (options.list_merges) ListMerges(groups);

  // The records whose position is epoch-corrected, as written (hip, component).
  for (const CatalogStar& s : catalog) {
    if (s.Has(astrodeck::kStarFlagEpochCorrected)) facts.corrected.push_back({s.hip, s.component});
  }
  std::sort(facts.corrected.begin(), facts.corrected.end());
  const MergeStats merge = MergeStatistics(groups, options);
  facts.catalog_size = catalog.size();
  facts.kept_apart = groups.size() - merge.merged_groups;
  for (int src = 0; src < 4; ++src) {
    for (std::size_t b = 0; b < kBins; ++b) facts.corrected_by_source[src] += records.epoch.sources[src][b];
  }

  std::string error;
  if (!astrodeck::io::WriteCatalog(options.out, catalog, CatalogHeader(sources, options, merge, facts), &error)) {
    std::fprintf(stderr, "astrodeck-make-catalog: %s\n", error.c_str());
    return 1;
  }
  PrintSummary(options, records, merge, facts, groups, catalog);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!ParseOptions(argc, argv, &options)) return 2;
  return Run(options);
}
