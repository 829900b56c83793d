// Shared by `solve` and `calibrate`: every frame of a folder through one sensor's pipeline,
// in time order, with tracking between frames and a progress bar.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/sensor_run.hpp"
#include "astrodeck/io/frame_folder.hpp"
#include "astrodeck/io/sensor_resources.hpp"

namespace astrodeck::cli {

// Options common to the commands that run the pipeline.
extern const std::vector<OptionSpec> kPipelineOptions;

struct FrameOutcome {
  const io::FrameRecord* record = nullptr;
  FrameSolution solution;  // kBadImage with the loader's reason when the image did not load
  double decode_ms = 0.0;  // reading and decoding the PNG (wall time, in its decode thread)
  double total_ms = 0.0;   // decode plus the whole per-frame path: the frame's own cost (the
                           // decodes run ahead in other threads, so a run takes less than the sum)
};

struct FolderRunner {
  io::FrameFolder folder;
  std::unique_ptr<io::SensorResources> resources;
};

// Reads DIR and the sensor file (--sensor), the catalog and the database; throws Failure
// with the files' error text. Checks that the folder was taken by that sensor. Before the
// run, and before the (possibly slow) database, the options named in `outputs` (e.g. "out",
// "plot") are checked when given: writable, and none of the inputs (frames.csv,
// session.yaml, the sensor file, the catalog, the images) nor another output.
using OutputOptions = std::vector<std::string>;  // names of options that are output files
FolderRunner OpenFolderRun(const ParsedArgs& args, const std::string& dir, const OutputOptions& outputs = {});
// The same with the sensor file given (`fuse` has one per head); the catalog and cache from
// the kPipelineOptions in `args`. `other_inputs`: the command's further input files (fuse:
// the calibrations, the fusion file, the rates), which no output may be either.
FolderRunner OpenFolderRun(const ParsedArgs& args, const std::string& dir, const std::string& sensor_path,
                           const OutputOptions& outputs = {}, const std::vector<std::string>& other_inputs = {});

// Runs every frame; `on_frame` sees each outcome in order. The first frame's prior is the
// design installation with the session's reference attitude, when the session has one. The
// images are decoded ahead in worker threads (frame_prefetch.hpp); the frames are processed
// in order on the calling thread, so the outcomes are those of a sequential run.
void RunFrames(FolderRunner& runner, bool tracking, const std::string& label,
               const std::function<void(const FrameOutcome&)>& on_frame);

}  // namespace astrodeck::cli
