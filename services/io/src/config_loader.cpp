#include "astrodeck/io/config_loader.hpp"

#include "yaml_reader.hpp"

namespace astrodeck::io {
namespace {

using detail::LoadDocument;
using detail::MapReader;
using detail::YamlContext;

// --- one reader per struct; each records what it read, validation happens afterwards ------

void ReadInstallation(MapReader map, InstallationAnglesDeg* out) {
  map.Read("azimuth_deg", &out->azimuth_deg, true);
  map.Read("elevation_deg", &out->elevation_deg, true);
  map.Read("roll_deg", &out->roll_deg, false);
  map.Finish();
}

void ReadCamera(MapReader map, CameraConfig* out) {
  map.Read("focal_length_mm", &out->focal_length_mm, true);
  map.Read("pixel_pitch_mm", &out->pixel_pitch_mm, true);
  MapReader principal = map.Map("principal_point", true);
  principal.Read("col_px", &out->principal_point_col_px, true);
  principal.Read("row_px", &out->principal_point_row_px, true);
  principal.Finish();
  map.Read("width_px", &out->width_px, true);
  map.Read("height_px", &out->height_px, true);
  map.Read("bit_depth", &out->bit_depth, false);
  MapReader distortion = map.Map("distortion", false);
  distortion.Read("k1", &out->distortion.k1, false);
  distortion.Read("k2", &out->distortion.k2, false);
  distortion.Read("k3", &out->distortion.k3, false);
  distortion.Read("p1", &out->distortion.p1, false);
  distortion.Read("p2", &out->distortion.p2, false);
  distortion.Finish();
  map.Finish();
}

bool ReadSensorId(MapReader& map, const char* key, SensorId* out, bool required) {
  std::string text;
  if (!map.Read(key, &text, required)) return false;
  if (!ParseSensorId(text, out)) {
    map.context()->AddError(map.MarkOf(key), map.PathOf(key), text, "unknown sensor id",
                            kSensorIdAllowed);
    return false;
  }
  return true;
}

void ReadSensor(MapReader root, SensorConfig* out) {
  ReadSensorId(root, "sensor", &out->id, true);
  out->name = std::string(SensorIdName(out->id));
  root.Read("name", &out->name, false);
  ReadCamera(root.Map("camera", true), &out->camera);
  ReadInstallation(root.Map("design_installation", true), &out->design_installation);
  root.Read("effective_wavelength_um", &out->effective_wavelength_um, false);
  std::string model;
  if (root.Read("refraction_model", &model, false) &&
      !ParseRefractionModel(model, &out->refraction_model)) {
    root.context()->AddError(root.MarkOf("refraction_model"), "refraction_model", model,
                             "unknown refraction model", kRefractionModelAllowed);
  }
  root.Read("magnitude_limit", &out->magnitude_limit, false);
  root.Finish();
}

void ReadEnvironment(MapReader root, EnvironmentConfig* out) {
  MapReader site = root.Map("site", true);
  site.Read("latitude_deg", &out->site.latitude_deg, true);
  site.Read("longitude_deg", &out->site.longitude_deg, true);
  site.Read("height_m", &out->site.height_m, false);
  site.Finish();
  MapReader weather = root.Map("weather", false);
  weather.Read("temperature_c", &out->weather.temperature_c, false);
  weather.Read("pressure_hpa", &out->weather.pressure_hpa, false);
  weather.Read("relative_humidity", &out->weather.relative_humidity, false);
  weather.Read("max_age_s", &out->weather.max_age_s, false);
  weather.Finish();
  MapReader eop = root.Map("earth_orientation", false);
  eop.Read("dut1_s", &out->earth_orientation.dut1_s, false);
  eop.Read("xp_arcsec", &out->earth_orientation.xp_arcsec, false);
  eop.Read("yp_arcsec", &out->earth_orientation.yp_arcsec, false);
  eop.Finish();
  root.Finish();
}

void ReadFusion(MapReader root, FusionConfig* out) {
  const YAML::Node sensors = root.Sequence("sensors", false);
  if (sensors.IsDefined()) {
    out->sensors.clear();
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      SensorId id{};
      const std::string text = sensors[i].IsScalar() ? sensors[i].Scalar() : std::string();
      if (ParseSensorId(text, &id)) {
        out->sensors.push_back(id);
      } else {
        root.context()->AddError(sensors[i].Mark(), "sensors[" + std::to_string(i) + "]", text,
                                 "unknown sensor id", kSensorIdAllowed);
      }
    }
  }
  root.Read("max_time_offset_s", &out->max_time_offset_s, false);
  root.Read("min_stars_per_sensor", &out->min_stars_per_sensor, false);
  root.Read("max_sensor_age_s", &out->max_sensor_age_s, false);
  root.Read("output_rate_hz", &out->output_rate_hz, false);
  const YAML::Node mounts = root.Sequence("radar_mounts", false);
  if (mounts.IsDefined()) {
    out->radar_mounts.clear();
    for (std::size_t i = 0; i < mounts.size(); ++i) {
      const std::string path = "radar_mounts[" + std::to_string(i) + "]";
      MapReader mount(root.context(), mounts[i], path);
      if (!mount.valid()) {
        root.context()->AddError(mounts[i].Mark(), path, "", "expected a map of keys", "");
        continue;
      }
      RadarMountConfig config;
      mount.Read("id", &config.id, true);
      mount.Read("name", &config.name, true);
      ReadInstallation(mount.Map("installation", true), &config.R_deck_from_mount_angles);
      mount.Finish();
      out->radar_mounts.push_back(config);
    }
  }
  root.Finish();
}

// Shared driver: load, read, validate, collect.
template <typename T, typename ReadFn, typename ValidateFn>
Loaded<T> Load(const std::string& name, const std::string* yaml_text, ReadFn read,
               ValidateFn validate) {
  YamlContext context(name);
  Loaded<T> result;
  YAML::Node root;
  if (LoadDocument(&context, yaml_text, &root)) {
    read(MapReader(&context, root, ""), &result.value);
    validate(context, result.value);
  }
  result.errors = context.TakeErrors();
  return result;
}

void ValidateSensor(YamlContext& context, const SensorConfig& config) {
  context.AddValidationIssues(config.Validate(), "");
}

void ValidateEnvironment(YamlContext& context, const EnvironmentConfig& config) {
  context.AddValidationIssues(config.site.Validate(), "site");
  context.AddValidationIssues(config.weather.Validate(), "weather");
  context.AddValidationIssues(config.earth_orientation.Validate(), "earth_orientation");
}

void ValidateFusion(YamlContext& context, const FusionConfig& config) {
  context.AddValidationIssues(config.Validate(), "");
}

}  // namespace

Loaded<SensorConfig> LoadSensorConfig(const std::string& path) {
  return Load<SensorConfig>(path, nullptr, ReadSensor, ValidateSensor);
}
Loaded<SensorConfig> ParseSensorConfig(const std::string& yaml_text, const std::string& name) {
  return Load<SensorConfig>(name, &yaml_text, ReadSensor, ValidateSensor);
}
Loaded<EnvironmentConfig> LoadEnvironmentConfig(const std::string& path) {
  return Load<EnvironmentConfig>(path, nullptr, ReadEnvironment, ValidateEnvironment);
}
Loaded<EnvironmentConfig> ParseEnvironmentConfig(const std::string& yaml_text,
                                                 const std::string& name) {
  return Load<EnvironmentConfig>(name, &yaml_text, ReadEnvironment, ValidateEnvironment);
}
Loaded<FusionConfig> LoadFusionConfig(const std::string& path) {
  return Load<FusionConfig>(path, nullptr, ReadFusion, ValidateFusion);
}
Loaded<FusionConfig> ParseFusionConfig(const std::string& yaml_text, const std::string& name) {
  return Load<FusionConfig>(name, &yaml_text, ReadFusion, ValidateFusion);
}

ConfigKind DetectConfigKind(const std::string& path, std::string* error) {
  YamlContext context(path);
  YAML::Node root;
  if (!LoadDocument(&context, nullptr, &root)) {
    const auto errors = context.TakeErrors();
    if (error != nullptr && !errors.empty()) *error = errors.front().ToString();
    return ConfigKind::kUnknown;
  }
  if (root["sensor"]) return ConfigKind::kSensor;
  if (root["site"]) return ConfigKind::kEnvironment;
  if (root["sensors"] || root["radar_mounts"] || root["max_time_offset_s"]) {
    return ConfigKind::kFusion;
  }
  if (error != nullptr) {
    *error = path + ": cannot tell the kind of config: expected a top-level key 'sensor' "
                    "(sensor), 'site' (environment) or 'sensors' (fusion)";
  }
  return ConfigKind::kUnknown;
}

}  // namespace astrodeck::io
