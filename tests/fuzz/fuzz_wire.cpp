// Fuzz targets for what arrives from the network or a recording:
//   cdr:  one byte choosing the topic (its index in topics::kAll), then a serialized sample;
//         it is deserialized by the generated type support (the code a DataReader runs) and
//         put through the conversion a service applies to it (convert.hpp).
//   mcap: a recording file, read by the MCAP reader that `astrodeck replay` uses.
// Seeds are samples and files of the committed recordings (tests/data/recordings), so every
// topic type starts from real data.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/mcap/mcap.hpp"
#include "fuzz_driver.hpp"

namespace astrodeck::fuzz {
namespace {

namespace fs = std::filesystem;

// Deserializes `cdr` as T; on success runs `use` (the service's conversion) on the sample.
template <typename T, typename Use>
std::string Decode(const std::vector<std::uint8_t>& cdr, Use use) {
  T sample;
  if (!dds::FromCdr(cdr, &sample)) return "";  // refused: what a reader does with it
  return use(sample);
}

template <typename T>
std::string NoCheck(const T&) {
  return "";
}

std::string Cdr(const std::string& input) {
  if (input.empty()) return "";
  const std::size_t topic = static_cast<unsigned char>(input[0]) % std::size(dds::topics::kAll);
  const std::vector<std::uint8_t> cdr(input.begin() + 1, input.end());
  const std::string name = dds::topics::kAll[topic].name;
  namespace t = dds::topics;
  if (name == t::kRawImage.name) {
    return Decode<msg::RawImage>(cdr, [](const msg::RawImage& m) -> std::string {
      std::string error;
      const cv::Mat image = dds::ImageFromMsg(m, &error);
      if (image.empty()) return error.empty() ? "image refused without a reason" : "";
      if (static_cast<std::size_t>(image.total() * image.elemSize()) > m.data().size()) return "image larger than its data";
      return "";
    });
  }
  if (name == t::kStarObservations.name) {
    return Decode<msg::StarObservations>(cdr, [](const msg::StarObservations& m) {
      (void)dds::HeadFrameFromMsg(m);
      return std::string();
    });
  }
  if (name == t::kInstallationCalibration.name || name == t::kCalibrationCandidate.name) {
    return Decode<msg::InstallationCalibration>(cdr, [](const msg::InstallationCalibration& m) {
      (void)dds::CalibrationFromMsg(m).Check();
      return std::string();
    });
  }
  if (name == t::kShipPosition.name) {
    return Decode<msg::ShipPosition>(cdr, [](const msg::ShipPosition& m) {
      (void)dds::SiteFromMsg(m).Validate();
      return std::string();
    });
  }
  if (name == t::kWeather.name) {
    return Decode<msg::Weather>(cdr, [](const msg::Weather& m) {
      (void)dds::WeatherFromMsg(m, WeatherConfig{}).Validate();
      return std::string();
    });
  }
  if (name == t::kReferenceAttitude.name) {
    return Decode<msg::ReferenceAttitude>(cdr, [](const msg::ReferenceAttitude& m) {
      (void)dds::ShipAttitudeAnglesFromMsg(m);
      return std::string();
    });
  }
  if (name == t::kAngularRate.name) {
    return Decode<msg::AngularRate>(cdr, [](const msg::AngularRate& m) {
      (void)dds::AngularRateFromMsg(m);
      return std::string();
    });
  }
  if (name == t::kShipAttitude.name) {
    return Decode<msg::ShipAttitude>(cdr, [](const msg::ShipAttitude& m) {
      (void)dds::ShipAttitudeAnglesFromMsg(m);
      return std::string();
    });
  }
  if (name == t::kRadarMountAttitude.name) {
    return Decode<msg::RadarMountAttitude>(cdr, [](const msg::RadarMountAttitude& m) {
      (void)dds::MountAttitudeAnglesFromMsg(m);
      return std::string();
    });
  }
  if (name == t::kEarthOrientation.name) {
    return Decode<msg::EarthOrientationSeries>(cdr, [](const msg::EarthOrientationSeries& m) -> std::string {
      std::string why;
      const EarthOrientationSeries series = dds::EarthOrientationSeriesFromMsg(m, &why);
      if (why.empty() == series.empty()) return "a series refused without a reason, or a reason with a series";
      if (!series.empty()) (void)series.At(series.first_mjd() + 0.5, EarthOrientationAgeLimits{});
      return "";
    });
  }
  if (name == t::kSensorAttitude.name) return Decode<msg::SensorAttitude>(cdr, NoCheck<msg::SensorAttitude>);
  if (name == t::kServiceStatus.name) return Decode<msg::ServiceStatus>(cdr, NoCheck<msg::ServiceStatus>);
  if (name == t::kCalibrationCommand.name) return Decode<msg::CalibrationCommand>(cdr, NoCheck<msg::CalibrationCommand>);
  if (name == t::kHeadAlignment.name) return Decode<msg::HeadAlignment>(cdr, NoCheck<msg::HeadAlignment>);
  return std::string("topic ") + name + " has no fuzz decoder: add it here";
}

std::string Mcap(const std::string& bytes) {
  const std::string path = WriteScratch("recording.mcap", bytes);
  std::string error;
  const std::unique_ptr<mcap::Reader> reader = mcap::Reader::Open(path, &error);
  if (!reader) return error.empty() ? "refused without a reason" : "";
  reader->ReadSummary();
  std::uint64_t messages = 0;
  const bool read = reader->ReadAll(
      [&](const mcap::Channel&, const mcap::Message&) {
        ++messages;
        return true;
      },
      &error);
  if (!read && error.empty()) return "read failed without a reason";
  return "";
}

// Up to three samples of every topic found in the recordings, prefixed by the topic's index.
std::vector<std::string> RecordedSamples() {
  std::vector<std::string> seeds;
  std::map<std::string, int> taken;
  for (const char* file : {"dock-images.mcap", "dock.mcap", "at-sea.mcap", "fault.mcap"}) {
    std::string error;
    const auto reader = mcap::Reader::Open(std::string(ASTRODECK_SOURCE_DIR) + "/tests/data/recordings/" + file, &error);
    if (!reader) continue;
    reader->ReadAll(
        [&](const mcap::Channel& channel, const mcap::Message& message) {
          for (std::size_t i = 0; i < std::size(dds::topics::kAll); ++i) {
            if (channel.topic != dds::topics::kAll[i].name || taken[channel.topic] >= 3) continue;
            ++taken[channel.topic];
            seeds.push_back(std::string(1, static_cast<char>(i)) + std::string(message.data.begin(), message.data.end()));
          }
          return true;
        },
        &error);
  }
  return seeds;
}

}  // namespace
}  // namespace astrodeck::fuzz

int main(int argc, char** argv) {
  using namespace astrodeck::fuzz;
  const std::vector<TargetSpec> targets = {
      {"cdr", false, Cdr, RecordedSamples},
      {"mcap", false, Mcap},
  };
  return FuzzMain(argc, argv, targets);
}
