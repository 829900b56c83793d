#include "astrodeck/io/sensor_resources.hpp"

#include "astrodeck/io/catalog_file.hpp"

namespace astrodeck::io {

std::unique_ptr<SensorResources> LoadSensorResources(const std::string& sensor_path, const std::string& catalog_path,
                                                     const std::string& cache_dir, std::string* error) {
  auto resources = std::make_unique<SensorResources>();
  Loaded<SensorSetup> setup = LoadSensorSetup(sensor_path);
  if (!setup.ok()) {
    *error = setup.ErrorText();
    return nullptr;
  }
  resources->setup = std::move(setup.value);
  Loaded<StarCatalog> catalog = LoadCatalog(catalog_path);
  if (!catalog.ok()) {
    *error = catalog.ErrorText();
    return nullptr;
  }
  resources->catalog = std::move(catalog.value);
  const SensorConfig& sensor = resources->setup.sensor;
  const NavigationStarParams params = NavigationStarParamsFor(
      sensor.magnitude_limit, sensor.camera.pixel_pitch_mm, sensor.camera.focal_length_mm, sensor.blend_separation_px);
  const PinholeCamera camera(sensor.camera);
  resources->database =
      LoadOrBuildIdentificationDatabase(resources->catalog, params, camera.FieldOfViewDiagonalRad(), cache_dir);
  resources->pipeline = std::make_unique<SensorPipeline>(sensor, resources->setup.pipeline, resources->catalog,
                                                         resources->database.database);
  return resources;
}

FrameConditions ConditionsOf(const FrameFolder& folder, const FrameRecord& frame) {
  FrameConditions conditions;
  conditions.utc = frame.utc;
  conditions.site = frame.position.value_or(folder.session.site);
  conditions.weather = folder.session.weather;
  conditions.earth_orientation = folder.session.earth_orientation;
  conditions.exposure_s = frame.exposure_s;
  return conditions;
}

}  // namespace astrodeck::io
