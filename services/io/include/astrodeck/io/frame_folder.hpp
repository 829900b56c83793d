// The frame folder: the simulator's output and the project's offline input format for real
// recordings (docs/frame-folder.md).
//
//   DIR/session.yaml   sensor, site, weather, earth_orientation, reference_attitude (dock)
//   DIR/frames.csv     file,utc,exposure_s[,latitude_deg,longitude_deg,height_m]
//   DIR/*.png          16- or 8-bit single-channel images, row 0 at the top
//
// utc is ISO 8601 with milliseconds and a Z, at mid-exposure.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/time.hpp"
#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io {

// The dock truth from theodolite and level, degrees.
struct ReferenceAttitudeDeg {
  double heading_deg = 0.0;
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
  // 1 sigma of the theodolite heading and of the level (pitch, roll), arcsec; 0: not given.
  double sigma_heading_arcsec = 0.0;
  double sigma_level_arcsec = 0.0;
};

struct SessionInfo {
  SensorId sensor = SensorId::kA1;
  SiteConfig site;
  WeatherConfig weather;
  EarthOrientationConfig earth_orientation;
  std::optional<ReferenceAttitudeDeg> reference_attitude;  // in dock only
};

struct FrameRecord {
  std::string file;  // relative to the folder
  UtcTime utc;       // mid-exposure
  double exposure_s = 0.0;
  std::optional<SiteConfig> position;  // at sea: the ship's position at the frame
  int line = 0;                        // line in frames.csv, for messages
};

struct FrameFolder {
  std::string dir;
  SessionInfo session;
  std::vector<FrameRecord> frames;
  std::string PathOf(const FrameRecord& frame) const { return dir + "/" + frame.file; }
};

// Reads session.yaml and frames.csv (not the images). Errors name the file, line and key
// or column; a bad session.yaml is an error for the whole folder.
Loaded<FrameFolder> ReadFrameFolder(const std::string& dir);

struct FrameImage {
  bool ok = false;
  cv::Mat image;      // CV_16UC1 or CV_8UC1
  std::string error;  // why not ok: missing, unreadable, wrong type
};
// The camera's image size: a frame of any other is refused from its PNG header, before it is
// decoded (a 1 MB PNG can claim 1 GiB of pixels).
struct ImageShape {
  int width_px = 0;
  int height_px = 0;
};

// Loads one frame's image: a regular file of at most 256 MiB, a single-channel 8- or 16-bit
// PNG, of `shape` when given (checked in the header first). A corrupt or missing file is a
// result, not an exception.
FrameImage LoadFrameImage(const FrameFolder& folder, const FrameRecord& frame, const ImageShape* shape = nullptr);

// Writes a frame folder: session.yaml at Open(), frames.csv line by line, PNGs.
class FrameFolderWriter {
 public:
  // Creates `dir` (and parents) when missing. `at_sea` adds the position columns.
  bool Open(const std::string& dir, const SessionInfo& session, bool at_sea, std::string* error);
  bool WriteFrame(const std::string& file, const UtcTime& utc, double exposure_s,
                  const SiteConfig* position, const cv::Mat& image, std::string* error);
  bool Close(std::string* error);
  ~FrameFolderWriter();

 private:
  std::string dir_;
  std::string csv_;
  bool at_sea_ = false;
  bool open_ = false;
};

// session.yaml text for a session (also used by tests).
std::string FormatSessionYaml(const SessionInfo& session);

}  // namespace astrodeck::io
