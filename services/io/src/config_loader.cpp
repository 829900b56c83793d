#include "astrodeck/io/config_loader.hpp"

#include <algorithm>

#include "yaml_reader.hpp"

namespace astrodeck::io {
namespace {

using detail::LoadDocument;
using detail::MapReader;
using detail::YamlContext;
using detail::ReadEarthOrientation;
using detail::ReadSite;
using detail::ReadWeather;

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

// `pipeline:` of a sensor file. Angles are given in arcsec in YAML, radians in core.
void ReadPipeline(MapReader map, PipelineConfig* out) {
  MapReader extraction = map.Map("extraction", false);
  ExtractionConfig& e = out->extraction;
  extraction.Read("background_tile_px", &e.background_tile_px, false);
  extraction.Read("background_row_step", &e.background_row_step, false);
  extraction.Read("threshold_sigma", &e.threshold_sigma, false);
  extraction.Read("psf_sigma_px", &e.psf_sigma_px, false);
  extraction.Read("matched_filter", &e.matched_filter, false);
  extraction.Read("min_area_px", &e.min_area_px, false);
  extraction.Read("max_area_px", &e.max_area_px, false);
  extraction.Read("gaussian_fit", &e.gaussian_fit, false);
  extraction.Read("streak_fit", &e.streak_fit, false);
  extraction.Read("saturation_adu", &e.saturation_adu, false);
  extraction.Read("max_saturated_fraction", &e.max_saturated_fraction, false);
  extraction.Read("gain_e_per_adu", &e.gain_e_per_adu, false);
  extraction.Read("learn_hot_pixels", &out->learn_hot_pixels, false);
  const YAML::Node hot = extraction.Sequence("hot_pixels", false);
  for (std::size_t i = 0; hot.IsDefined() && i < hot.size(); ++i) {
    const YAML::Node pixel = hot[i];
    try {
      if (!pixel.IsSequence() || pixel.size() != 2) throw YAML::Exception(pixel.Mark(), "");
      out->hot_pixels.emplace_back(pixel[0].as<int>(), pixel[1].as<int>());
    } catch (const YAML::Exception&) {
      extraction.context()->AddError(pixel.Mark(), extraction.PathOf("hot_pixels") + "[" + std::to_string(i) + "]",
                                     YAML::Dump(pixel), "not a pixel", "[column, row] integers");
    }
  }
  extraction.Finish();

  MapReader identification = map.Map("identification", false);
  IdentificationConfig& id = out->identification;
  double arcsec = 0.0;
  if (identification.Read("pair_tolerance_arcsec", &arcsec, false)) id.pair_tolerance_rad = arcsec * kArcsecToRad;
  if (identification.Read("verify_gate_arcsec", &arcsec, false)) id.verify_gate_rad = arcsec * kArcsecToRad;
  identification.Read("max_detections", &id.max_detections, false);
  identification.Read("max_false_match_probability", &id.max_false_match_probability, false);
  identification.Read("min_matched_stars", &id.min_matched_stars, false);
  identification.Read("time_limit_ms", &id.time_limit_ms, false);
  identification.Finish();

  MapReader tracking = map.Map("tracking", false);
  TrackingConfig& t = out->tracking;
  tracking.Read("enabled", &t.enabled, false);
  tracking.Read("coarse_gate_px", &t.coarse_gate_px, false);
  tracking.Read("fine_gate_arcsec", &t.fine_gate_arcsec, false);
  tracking.Read("min_tracked_stars", &t.min_tracked_stars, false);
  tracking.Read("max_prior_age_s", &t.max_prior_age_s, false);
  tracking.Read("extra_magnitudes", &t.extra_magnitudes, false);
  tracking.Read("windowed", &t.windowed, false);
  tracking.Read("window_margin_px", &t.window_margin_px, false);
  tracking.Read("full_frame_every", &t.full_frame_every, false);
  tracking.Read("exposure_correction", &t.exposure_correction, false);
  tracking.Read("exposure_correction_window_s", &t.exposure_correction_window_s, false);
  tracking.Finish();

  MapReader attitude = map.Map("attitude", false);
  attitude.Read("min_stars", &out->attitude.min_stars, false);
  attitude.Read("outlier_k_sigma", &out->attitude.outlier_k_sigma, false);
  attitude.Finish();

  MapReader noise = map.Map("noise", false);
  noise.Read("centroid_scale", &out->noise.centroid_scale, false);
  noise.Read("streak_fit_scale", &out->noise.streak_fit_scale, false);
  noise.Read("centroid_floor_px", &out->noise.centroid_floor_px, false);
  noise.Read("systematic_arcsec", &out->noise.systematic_arcsec, false);
  noise.Read("residual_scaling", &out->noise.residual_scaling, false);
  noise.Read("residual_prior_dof", &out->noise.residual_prior_dof, false);
  noise.Finish();

  MapReader streak = map.Map("streak_check", false);
  streak.Read("enabled", &out->streak_check.enabled, false);
  streak.Read("min_median_length_px", &out->streak_check.min_median_length_px, false);
  streak.Read("min_length_fraction", &out->streak_check.min_length_fraction, false);
  streak.Finish();
  map.Finish();
}

void ReadSensor(MapReader& root, SensorConfig* out) {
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
  root.Read("blend_separation_px", &out->blend_separation_px, false);
}

void ReadService(MapReader map, SensorServiceConfig* out) {
  map.Read("calibration_file", &out->calibration_file, false);
  std::string mode;
  if (map.Read("start_mode", &mode, false) && !ParseSensorServiceMode(mode, &out->start_mode)) {
    map.context()->AddError(map.MarkOf("start_mode"), map.PathOf("start_mode"), mode, "unknown mode",
                            kSensorServiceModeAllowed);
  }
  map.Read("calibration_frames", &out->calibration_frames, false);
  map.Read("max_position_age_s", &out->max_position_age_s, false);
  map.Read("status_period_s", &out->status_period_s, false);
  map.Read("candidate_threshold_arcsec", &out->candidate_threshold_arcsec, false);
  map.Read("service_id", &out->service_id, false);
  MapReader calibration = map.Map("calibration", false);
  calibration.Read("min_frames", &out->calibration.min_frames, false);
  calibration.Read("min_stars_per_frame", &out->calibration.min_stars_per_frame, false);
  calibration.Read("max_frame_residual_arcsec", &out->calibration.max_frame_residual_arcsec, false);
  calibration.Read("max_frame_deviation_arcsec", &out->calibration.max_frame_deviation_arcsec, false);
  calibration.Read("frame_outlier_k_sigma", &out->calibration.frame_outlier_k_sigma, false);
  MapReader target = calibration.Map("target_sigma_arcsec", false);
  target.Read("azimuth", &out->calibration.target_sigma_arcsec.azimuth, false);
  target.Read("elevation", &out->calibration.target_sigma_arcsec.elevation, false);
  target.Read("roll", &out->calibration.target_sigma_arcsec.roll, false);
  target.Finish();
  calibration.Finish();
  map.Finish();
}

void ReadSensorSetup(MapReader root, SensorSetup* out) {
  ReadSensor(root, &out->sensor);
  ReadPipeline(root.Map("pipeline", false), &out->pipeline);
  ReadService(root.Map("service", false), &out->service);
  root.Finish();
}

// Directory part of a path, with a trailing slash ("" for a bare file name).
std::string DirectoryOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

void ReadEnvironment(MapReader root, EnvironmentConfig* out, const std::string& environment_path) {
  MapReader site = root.Map("site", true);
  ReadSite(site, &out->site);
  site.Finish();
  ReadWeather(root.Map("weather", false), &out->weather);
  ReadEarthOrientation(root.Map("earth_orientation", false), &out->earth_orientation);
  MapReader series = root.Map("earth_orientation_file", false);
  if (series.valid()) {
    series.Read("path", &out->earth_orientation_file, true);
    series.Read("warn_after_days", &out->earth_orientation_age.warn_after_days, false);
    series.Read("degrade_after_days", &out->earth_orientation_age.degrade_after_days, false);
    series.Finish();
    if (!out->earth_orientation_file.empty() && out->earth_orientation_file.front() != '/') {
      out->earth_orientation_file = DirectoryOf(environment_path) + out->earth_orientation_file;
    }
  }
  root.Finish();
}

void ReadFusion(MapReader root, FusionConfig* out, const std::string& fusion_path) {
  const YAML::Node heads = root.Sequence("heads", false);
  if (heads.IsDefined()) {
    out->heads.clear();
    for (std::size_t i = 0; i < heads.size(); ++i) {
      const std::string path = "heads[" + std::to_string(i) + "]";
      MapReader entry(root.context(), heads[i], path);
      if (!entry.valid()) {
        root.context()->AddError(heads[i].Mark(), path, "", "expected a map of keys {id, sensor}", "");
        continue;
      }
      FusionHeadConfig head;
      std::string id;
      if (entry.Read("id", &id, true) && !ParseSensorId(id, &head.id)) {
        root.context()->AddError(entry.MarkOf("id"), path + ".id", id, "unknown sensor id", kSensorIdAllowed);
      }
      if (entry.Read("sensor", &head.sensor_file, true) && !head.sensor_file.empty() && head.sensor_file[0] != '/') {
        head.sensor_file = DirectoryOf(fusion_path) + head.sensor_file;  // relative to the fusion file
      }
      entry.Read("timestamp_sigma_s", &head.timestamp_sigma_s, false);
      MapReader mount = entry.Map("mount_motion", false);
      mount.Read("sigma_roll_arcsec", &head.mount_sigma_roll_arcsec, false);
      mount.Read("sigma_y_arcsec", &head.mount_sigma_y_arcsec, false);
      mount.Read("sigma_z_arcsec", &head.mount_sigma_z_arcsec, false);
      mount.Finish();
      entry.Finish();
      out->heads.push_back(head);
    }
  }
  root.Read("max_skew_s", &out->max_skew_s, false);
  root.Read("min_stars_per_sensor", &out->min_stars_per_sensor, false);
  root.Read("max_sensor_age_s", &out->max_sensor_age_s, false);
  root.Read("consistency_chi2", &out->consistency_chi2, false);
  MapReader motion = root.Map("motion", false);
  if (motion.valid()) {
    motion.Read("window_s", &out->motion.window_s, false);
    motion.Read("polynomial_degree", &out->motion.polynomial_degree, false);
    motion.Read("max_rate_age_s", &out->motion.max_rate_age_s, false);
    motion.Finish();
  }
  MapReader alignment = root.Map("alignment", false);
  if (alignment.valid()) {
    alignment.Read("window_s", &out->alignment.window_s, false);
    alignment.Read("alarm_arcsec", &out->alignment.alarm_arcsec, false);
    alignment.Read("min_epochs", &out->alignment.min_epochs, false);
    alignment.Finish();
  }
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
      ReadInstallation(mount.Map("installation", true), &config.installation);
      mount.Read("sigma_arcsec", &config.sigma_arcsec, false);
      mount.Finish();
      out->radar_mounts.push_back(config);
    }
  }
  root.Finish();
}

bool ReadUtc(MapReader& map, const char* key, UtcTime* out, bool required) {
  std::string text;
  if (!map.Read(key, &text, required)) return false;
  const UtcParseResult parsed = ParseIso8601Utc(text);
  if (parsed.status == TimeStatus::kInvalid) {
    map.context()->AddError(map.MarkOf(key), map.PathOf(key), text, "not a UTC time",
                            "ISO 8601 like 2013-03-15T13:00:00.000Z");
    return false;
  }
  *out = parsed.utc;
  return true;
}

void ReadTerms(MapReader& map, const char* key, std::vector<Sinusoid>* out) {
  const YAML::Node terms = map.Sequence(key, false);
  if (!terms.IsDefined()) return;
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const std::string path = map.PathOf(key) + "[" + std::to_string(i) + "]";
    MapReader term(map.context(), terms[i], path);
    if (!term.valid()) {
      map.context()->AddError(terms[i].Mark(), path, "", "expected a map of keys", "");
      continue;
    }
    Sinusoid sinusoid;
    term.Read("amplitude_deg", &sinusoid.amplitude_deg, true);
    term.Read("period_s", &sinusoid.period_s, true);
    term.Read("phase_deg", &sinusoid.phase_deg, false);
    term.Finish();
    out->push_back(sinusoid);
  }
}

void ReadImaging(MapReader map, ImagingConfig* out) {
  map.Read("psf_sigma_px", &out->psf_sigma_px, false);
  map.Read("zero_point_e_per_s", &out->zero_point_e_per_s, false);
  map.Read("extinction_mag_per_airmass", &out->extinction_mag_per_airmass, false);
  map.Read("sky_background_e_per_px_per_s", &out->sky_background_e_per_px_per_s, false);
  map.Read("dark_current_e_per_px_per_s", &out->dark_current_e_per_px_per_s, false);
  map.Read("read_noise_e", &out->read_noise_e, false);
  map.Read("gain_e_per_adu", &out->gain_e_per_adu, false);
  map.Read("bias_adu", &out->bias_adu, false);
  map.Read("full_well_e", &out->full_well_e, false);
  map.Read("hot_pixel_count", &out->hot_pixel_count, false);
  std::uint32_t hot_seed = static_cast<std::uint32_t>(out->hot_pixel_seed);
  if (map.Read("hot_pixel_seed", &hot_seed, false)) out->hot_pixel_seed = hot_seed;
  map.Read("hot_pixel_e_per_s", &out->hot_pixel_e_per_s, false);
  std::string noise;
  if (map.Read("noise", &noise, false)) {
    if (noise == "true" || noise == "on") out->noise = true;
    else if (noise == "false" || noise == "off") out->noise = false;
    else map.context()->AddError(map.MarkOf("noise"), map.PathOf("noise"), noise, "not a boolean", "true, false");
  }
  map.Finish();
}

void ReadScenario(MapReader root, ScenarioConfig* out, const std::string& scenario_path) {
  root.Read("name", &out->name, true);
  ReadUtc(root, "start_utc", &out->start_utc, true);
  root.Read("frame_rate_hz", &out->frame_rate_hz, true);
  std::string mode;
  if (root.Read("mode", &mode, true)) {
    if (mode == "dock") out->dock = true;
    else if (mode == "sea") out->dock = false;
    else root.context()->AddError(root.MarkOf("mode"), "mode", mode, "unknown mode", "one of dock, sea");
  }
  MapReader track = root.Map("track", true);
  ReadSite(track, &out->track.start);
  track.Read("course_deg", &out->track.course_deg, false);
  track.Read("speed_mps", &out->track.speed_mps, false);
  track.Finish();
  MapReader attitude = root.Map("attitude", true);
  attitude.Read("heading_deg", &out->attitude.heading_deg, true);
  attitude.Read("pitch_deg", &out->attitude.pitch_deg, false);
  attitude.Read("roll_deg", &out->attitude.roll_deg, false);
  ReadTerms(attitude, "heading_terms", &out->attitude.heading_terms);
  ReadTerms(attitude, "pitch_terms", &out->attitude.pitch_terms);
  ReadTerms(attitude, "roll_terms", &out->attitude.roll_terms);
  attitude.Finish();
  ReadWeather(root.Map("weather", false), &out->weather);
  ReadEarthOrientation(root.Map("earth_orientation", false), &out->earth_orientation);
  std::string model;
  if (root.Read("truth_refraction_model", &model, false) &&
      !ParseRefractionModel(model, &out->truth_refraction_model)) {
    root.context()->AddError(root.MarkOf("truth_refraction_model"), "truth_refraction_model", model,
                             "unknown refraction model", kRefractionModelAllowed);
  }
  root.Read("truth_wavelength_um", &out->truth_wavelength_um, false);
  root.Read("exposure_s", &out->exposure_s, false);
  root.Read("seeing_sigma_arcsec", &out->seeing_sigma_arcsec, false);
  root.Read("scintillation_sigma", &out->scintillation_sigma, false);
  MapReader gyro = root.Map("gyro", false);
  if (gyro.valid()) {
    out->gyro.enabled = true;
    gyro.Read("rate_hz", &out->gyro.rate_hz, false);
    gyro.Read("noise_arcsec_per_s", &out->gyro.noise_arcsec_per_s, false);
    gyro.Finish();
  }

  root.Read("magnitude_limit", &out->magnitude_limit, false);
  ReadImaging(root.Map("imaging", false), &out->imaging);
  MapReader false_objects = root.Map("false_objects", false);
  false_objects.Read("satellite_streaks_per_frame", &out->false_objects.satellite_streaks_per_frame, false);
  false_objects.Read("cosmic_rays_per_frame", &out->false_objects.cosmic_rays_per_frame, false);
  false_objects.Finish();
  MapReader clouds = root.Map("clouds", false);
  clouds.Read("dropout_probability", &out->clouds.dropout_probability, false);
  clouds.Read("max_clouded_transparency", &out->clouds.max_clouded_transparency, false);
  clouds.Finish();
  std::uint32_t seed = 1;
  if (root.Read("seed", &seed, false)) out->seed = seed;

  const YAML::Node sensors = root.Sequence("sensors", true);
  for (std::size_t i = 0; sensors.IsDefined() && i < sensors.size(); ++i) {
    const std::string path = "sensors[" + std::to_string(i) + "]";
    MapReader entry(root.context(), sensors[i], path);
    if (!entry.valid()) {
      root.context()->AddError(sensors[i].Mark(), path, "", "expected a map of keys", "");
      continue;
    }
    SimulatedSensorConfig sensor;
    if (entry.Read("config", &sensor.sensor_config, true)) {
      // Relative to the scenario file, so scenarios can be run from any directory.
      const std::string sensor_path = !sensor.sensor_config.empty() && sensor.sensor_config[0] == '/'
                                          ? sensor.sensor_config
                                          : DirectoryOf(scenario_path) + sensor.sensor_config;
      const Loaded<SensorConfig> loaded = LoadSensorConfig(sensor_path);
      for (const ConfigError& error : loaded.errors) {
        root.context()->AddError(entry.MarkOf("config"), path + ".config", sensor_path,
                                 error.ToString(), "");
      }
      sensor.sensor = loaded.value;
    }
    MapReader installation = entry.Map("true_installation", true);
    ReadInstallation(installation, &sensor.true_installation);
    entry.Read("frames", &sensor.frames, true);
    entry.Read("time_offset_s", &sensor.time_offset_s, false);
    MapReader mount = entry.Map("mount_motion", false);
    mount.Read("sigma_roll_arcsec", &sensor.mount_motion.sigma_roll_arcsec, false);
    mount.Read("sigma_y_arcsec", &sensor.mount_motion.sigma_y_arcsec, false);
    mount.Read("sigma_z_arcsec", &sensor.mount_motion.sigma_z_arcsec, false);
    mount.Read("correlation_time_s", &sensor.mount_motion.correlation_time_s, false);
    mount.Finish();
    entry.Read("timestamp_jitter_s", &sensor.timestamp_jitter_s, false);
    entry.Read("focal_drift_ppm_per_hour", &sensor.focal_drift_ppm_per_hour, false);
    MapReader flexure = entry.Map("flexure", false);
    flexure.Read("offset_bow_arcsec", &sensor.flexure.offset_bow_arcsec, false);
    flexure.Read("offset_up_arcsec", &sensor.flexure.offset_up_arcsec, false);
    flexure.Read("offset_starboard_arcsec", &sensor.flexure.offset_starboard_arcsec, false);
    flexure.Read("wander_sigma_arcsec", &sensor.flexure.wander_sigma_arcsec, false);
    flexure.Read("wander_correlation_time_s", &sensor.flexure.wander_correlation_time_s, false);
    flexure.Finish();
    entry.Finish();
    out->sensors.push_back(sensor);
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

void ValidateSensorSetup(YamlContext& context, const SensorSetup& setup) {
  context.AddValidationIssues(setup.sensor.Validate(), "");
  context.AddValidationIssues(setup.pipeline.Validate(), "pipeline");
  context.AddValidationIssues(setup.service.Validate(), "service");
}

Loaded<SensorConfig> SensorPart(Loaded<SensorSetup> setup) {
  Loaded<SensorConfig> result;
  result.value = setup.value.sensor;
  result.errors = std::move(setup.errors);
  return result;
}

void ValidateEnvironment(YamlContext& context, const EnvironmentConfig& config) {
  context.AddValidationIssues(config.site.Validate(), "site");
  context.AddValidationIssues(config.weather.Validate(), "weather");
  context.AddValidationIssues(config.earth_orientation.Validate(), "earth_orientation");
  context.AddValidationIssues(config.earth_orientation_age.Validate(), "earth_orientation_file");
}

void ValidateFusion(YamlContext& context, const FusionConfig& config) {
  context.AddValidationIssues(config.Validate(), "");
}

void ValidateScenario(YamlContext& context, const ScenarioConfig& config) {
  ConfigIssues issues = config.Validate();
  // A sensor file's own errors were reported above, with the sensor file's name.
  issues.erase(std::remove_if(issues.begin(), issues.end(),
                              [](const ConfigIssue& issue) {
                                return issue.key.find("].sensor.") != std::string::npos;
                              }),
               issues.end());
  context.AddValidationIssues(issues, "");
}

}  // namespace

namespace detail {

void ReadSite(MapReader& site, SiteConfig* out, bool all_required) {
  site.Read("latitude_deg", &out->latitude_deg, true);
  site.Read("longitude_deg", &out->longitude_deg, true);
  site.Read("height_m", &out->height_m, all_required);
}

void ReadWeather(MapReader weather, WeatherConfig* out, bool all_required) {
  weather.Read("temperature_c", &out->temperature_c, all_required);
  weather.Read("pressure_hpa", &out->pressure_hpa, all_required);
  weather.Read("relative_humidity", &out->relative_humidity, all_required);
  weather.Read("max_age_s", &out->max_age_s, false);
  weather.Finish();
}

void ReadEarthOrientation(MapReader eop, EarthOrientationConfig* out, bool all_required) {
  eop.Read("dut1_s", &out->dut1_s, all_required);
  eop.Read("xp_arcsec", &out->xp_arcsec, all_required);
  eop.Read("yp_arcsec", &out->yp_arcsec, all_required);
  eop.Finish();
}

}  // namespace detail

Loaded<SensorSetup> LoadSensorSetup(const std::string& path) {
  return Load<SensorSetup>(path, nullptr, ReadSensorSetup, ValidateSensorSetup);
}
Loaded<SensorSetup> ParseSensorSetup(const std::string& yaml_text, const std::string& name) {
  return Load<SensorSetup>(name, &yaml_text, ReadSensorSetup, ValidateSensorSetup);
}
Loaded<SensorConfig> LoadSensorConfig(const std::string& path) { return SensorPart(LoadSensorSetup(path)); }
Loaded<SensorConfig> ParseSensorConfig(const std::string& yaml_text, const std::string& name) {
  return SensorPart(ParseSensorSetup(yaml_text, name));
}
Loaded<EnvironmentConfig> LoadEnvironmentConfig(const std::string& path) {
  return Load<EnvironmentConfig>(
      path, nullptr, [&path](MapReader root, EnvironmentConfig* out) { ReadEnvironment(root, out, path); },
      ValidateEnvironment);
}
Loaded<EnvironmentConfig> ParseEnvironmentConfig(const std::string& yaml_text,
                                                 const std::string& name) {
  return Load<EnvironmentConfig>(
      name, &yaml_text, [&name](MapReader root, EnvironmentConfig* out) { ReadEnvironment(root, out, name); },
      ValidateEnvironment);
}
Loaded<FusionConfig> LoadFusionConfig(const std::string& path) {
  return Load<FusionConfig>(path, nullptr, [&path](MapReader root, FusionConfig* out) { ReadFusion(root, out, path); },
                            ValidateFusion);
}
Loaded<FusionConfig> ParseFusionConfig(const std::string& yaml_text, const std::string& name) {
  return Load<FusionConfig>(name, &yaml_text, [&name](MapReader root, FusionConfig* out) { ReadFusion(root, out, name); },
                            ValidateFusion);
}

Loaded<ScenarioConfig> LoadScenarioConfig(const std::string& path) {
  return Load<ScenarioConfig>(path, nullptr,
                              [&path](MapReader root, ScenarioConfig* out) { ReadScenario(root, out, path); },
                              ValidateScenario);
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
  if (root["start_utc"] || root["mode"]) return ConfigKind::kScenario;
  if (root["heads"] || root["radar_mounts"] || root["max_skew_s"]) {
    return ConfigKind::kFusion;
  }
  if (error != nullptr) {
    *error = path + ": cannot tell the kind of config: expected a top-level key 'sensor' "
                    "(sensor), 'site' (environment), 'start_utc' (scenario) or 'heads' (fusion)";
  }
  return ConfigKind::kUnknown;
}

}  // namespace astrodeck::io
