// astrodeck observe: where a catalog star is seen from a site at an instant — the full
// apparent place (ERFA) plus refraction at the star's own elevation.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "astrodeck/core/apparent_place.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "commands.hpp"
#include "astrodeck/app/program.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"hip", "N", "Hipparcos number of a catalog star (V <= 7.5)"},
    {"utc", "TIME", "UTC instant, ISO 8601: 2013-03-15T13:00:00.000Z"},
    {"lat", "DEG", "WGS84 geodetic latitude [-90, 90]"},
    {"lon", "DEG", "east longitude [-180, 360]"},
    {"height", "M", "height above the ellipsoid [-500, 10000], default 0"},
    {"dut1", "S", "UT1 - UTC [-0.9, 0.9], default 0"},
    {"xp", "ARCSEC", "polar motion x [-1, 1], default 0"},
    {"yp", "ARCSEC", "polar motion y [-1, 1], default 0"},
    {"pressure", "HPA", "pressure [0, 1200], default 1013.25; 0 turns refraction off"},
    {"temperature", "C", "temperature [-60, 60], default 10"},
    {"humidity", "0..1", "relative humidity [0, 1], default 0.5"},
    {"wavelength", "UM", "effective wavelength [0.3, 2], default 0.65"},
    {"refraction", "MODEL", "none | paper | erfa, default erfa"},
    {"catalog", "FILE", "catalog file, default $ASTRODECK_CATALOG or the bundled one"},
    {"json", "", "print one JSON object"},
};

}  // namespace

int RunObserve(const std::vector<std::string>& argv) {
  const ParsedArgs args("observe", kOptions, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck observe --hip N --utc TIME --lat DEG --lon DEG [options]\n\n"
        "Prints the star's observed azimuth (from north toward east) and elevation, and the\n"
        "refraction applied. Apparent place: proper motion and parallax, light deflection,\n"
        "annual and diurnal aberration, IAU 2006/2000A precession-nutation, Earth rotation,\n"
        "polar motion (ERFA).\n\n%s",
        FormatOptions(kOptions).c_str());
    return 0;
  }
  const std::string hip_text = args.Required("hip");
  char* end = nullptr;
  const unsigned long hip = std::strtoul(hip_text.c_str(), &end, 10);
  if (hip_text.empty() || *end != '\0' || hip == 0 || hip > 120404) {
    throw UsageError("observe: --hip '" + hip_text + "' is not a Hipparcos number; allowed 1..120404");
  }
  const UtcParseResult utc = ParseIso8601Utc(args.Required("utc"));
  if (utc.status == TimeStatus::kInvalid) throw UsageError("observe: --utc " + utc.error);

  SkyConditions conditions;
  conditions.utc = utc.utc;
  args.Required("lat");
  args.Required("lon");
  conditions.site.latitude_deg = *args.Number("lat", -90.0, 90.0, "deg");
  conditions.site.longitude_deg = *args.Number("lon", -180.0, 360.0, "deg");
  conditions.site.height_m = args.Number("height", -500.0, 10000.0, "m").value_or(0.0);
  conditions.earth_orientation.dut1_s = args.Number("dut1", -0.9, 0.9, "s").value_or(0.0);
  conditions.earth_orientation.xp_arcsec = args.Number("xp", -1.0, 1.0, "arcsec").value_or(0.0);
  conditions.earth_orientation.yp_arcsec = args.Number("yp", -1.0, 1.0, "arcsec").value_or(0.0);

  RefractionParams refraction_params;
  refraction_params.pressure_hpa = args.Number("pressure", 0.0, 1200.0, "hPa").value_or(1013.25);
  refraction_params.temperature_c = args.Number("temperature", -60.0, 60.0, "C").value_or(10.0);
  refraction_params.relative_humidity = args.Number("humidity", 0.0, 1.0).value_or(0.5);
  refraction_params.wavelength_um = args.Number("wavelength", 0.3, 2.0, "um").value_or(0.65);
  if (const auto model = args.Value("refraction")) {
    if (!ParseRefractionModel(*model, &refraction_params.model)) {
      throw UsageError("observe: --refraction '" + *model + "' is unknown; allowed " +
                       kRefractionModelAllowed);
    }
  }

  const std::string catalog_path = args.Value("catalog").value_or(app::DefaultCatalogPath());
  const io::Loaded<StarCatalog> catalog = io::LoadCatalog(catalog_path);
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  const CatalogStar* star = catalog.value.FindHip(static_cast<std::uint32_t>(hip));
  if (star == nullptr) {
    throw UsageError("observe: --hip " + hip_text + " is not in the catalog " + catalog_path +
                     " (HIP stars with V <= 7.5)");
  }

  const SkyFrame frame = PrepareSkyFrame(conditions);
  if (!frame.usable()) throw Failure(frame.reason());
  if (frame.status() == SkyFrameStatus::kDubiousYear || utc.status == TimeStatus::kDubiousYear) {
    std::fprintf(stderr, "astrodeck observe: warning: %s is past ERFA's leap-second table "
                         "(dubious year); result computed with the last known TAI-UTC\n",
                 FormatIso8601Utc(utc.utc).c_str());
  }
  const Refraction refraction(refraction_params);
  const ObservedPlace place = frame.Observe(*star, refraction);
  const bool rejected = place.status != ObservedPlaceStatus::kOk;
  if (rejected) {
    std::fprintf(stderr, "astrodeck observe: warning: HIP %lu is below 5 deg elevation: rejected "
                         "for attitude (no refraction model is trusted there)\n", hip);
  }
  const char* status = rejected ? "below_5deg_elevation" : "ok";
  const double azimuth_deg = place.azimuth_rad * kRadToDeg;
  const double elevation_deg = place.observed_elevation_rad * kRadToDeg;
  const double refraction_arcsec = place.refraction_rad * kRadToArcsec;
  if (args.Flag("json")) {
    std::printf("{\"hip\": %lu, \"utc\": \"%s\", \"azimuth_deg\": %.9f, \"elevation_deg\": %.9f, "
                "\"refraction_arcsec\": %.4f, \"true_elevation_deg\": %.9f, "
                "\"refraction_model\": \"%s\", \"status\": \"%s\"}\n",
                hip, FormatIso8601Utc(utc.utc).c_str(), azimuth_deg, elevation_deg,
                refraction_arcsec, place.true_elevation_rad * kRadToDeg,
                RefractionModelName(refraction_params.pressure_hpa > 0.0 ? refraction_params.model
                                                                         : RefractionModel::kNone),
                status);
  } else {
    std::printf("HIP %lu (V %.2f) at %s from %.7f, %.7f, %.1f m\n", hip, star->v_mag,
                FormatIso8601Utc(utc.utc).c_str(), conditions.site.latitude_deg,
                conditions.site.longitude_deg, conditions.site.height_m);
    std::printf("  azimuth          %13.9f deg  (from north toward east)\n", azimuth_deg);
    std::printf("  elevation        %13.9f deg  (observed, with refraction)\n", elevation_deg);
    std::printf("  true elevation   %13.9f deg  (topocentric, no refraction)\n",
                place.true_elevation_rad * kRadToDeg);
    std::printf("  refraction       %13.4f arcsec  (model %s)\n", refraction_arcsec,
                RefractionModelName(refraction_params.pressure_hpa > 0.0 ? refraction_params.model
                                                                         : RefractionModel::kNone));
    std::printf("  status           %s\n", status);
  }
  return 0;
}

}  // namespace astrodeck::cli
