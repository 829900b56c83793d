// What one sensor's pipeline needs, loaded from files in one step: the sensor file (with its
// `pipeline:` section), the catalog and the identification database (disk cache). Used by
// `astrodeck solve`, `astrodeck calibrate` and astrodeck-sensor alike.
#pragma once

#include <memory>
#include <string>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/frame_folder.hpp"
#include "astrodeck/io/identification_cache.hpp"

namespace astrodeck::io {

struct SensorResources {
  SensorSetup setup;
  StarCatalog catalog;
  CachedDatabase database;
  // Refers to catalog and database above: the struct is not copyable or movable.
  std::unique_ptr<SensorPipeline> pipeline;

  SensorResources() = default;
  SensorResources(const SensorResources&) = delete;
  SensorResources& operator=(const SensorResources&) = delete;
};

// nullptr and `error` (every problem, one per line, naming file, line and key) on failure.
// An empty `cache_dir` builds the database in memory.
std::unique_ptr<SensorResources> LoadSensorResources(const std::string& sensor_path, const std::string& catalog_path,
                                                     const std::string& cache_dir, std::string* error);

// The frame's instant, position (the frame's own at sea, else the session's site), weather
// and Earth orientation.
FrameConditions ConditionsOf(const FrameFolder& folder, const FrameRecord& frame);

}  // namespace astrodeck::io
