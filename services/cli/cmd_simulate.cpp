// astrodeck simulate SCENARIO.yaml --out DIR | --publish: physically faithful star-sensor
// frames from a scenario's truth, as frame folders (+ truth.yaml) or live over DDS.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "astrodeck/core/simulator.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/rate_file.hpp"
#include "astrodeck/io/frame_folder.hpp"
#include "astrodeck/io/truth_file.hpp"
#include "commands.hpp"
#include "astrodeck/app/program.hpp"
#include "progress.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"out", "DIR", "write one frame folder per sensor (DIR/A1, DIR/A2) and DIR/truth.yaml"},
    {"publish", "", "publish live over DDS instead (raw images, position, weather, reference)"},
    {"rate", "X", "with --publish: play X times real time (0.01..100), default 1"},
    {"domain", "N", "with --publish: DDS domain id (0..232), default 0"},
    {"dds-profile", "NAME", "participant profile, default astrodeck_participant"},
    {"wait-for-readers", "N", "with --publish: wait up to 30 s for N raw-image readers first (matches summed over\n"
                                         "the heads: a reader of every head, such as a recorder, counts once per head);\n"
                                         "then each head's first frame waits until those readers acknowledge it"},
    {"prerender", "", "with --publish: render every frame before publishing (at most 4 GiB), so the\n"
                      "simulator costs no CPU while the system under test runs (latency benchmarks)"},
    {"repeat", "N", "with --prerender: play the frames N times (1..1000), each pass stamped after the\n"
                    "last (the sky in the images does not move on: a load test, not an accuracy one)"},
    {"frames", "N", "limit every sensor to its first N frames"},
    {"catalog", "FILE", "catalog file, default $ASTRODECK_CATALOG or the bundled one"},
};

io::SessionInfo SessionFor(const ScenarioConfig& scenario, const SimulatedSensorConfig& sensor) {
  io::SessionInfo session;
  session.sensor = sensor.sensor.id;
  session.site = scenario.track.start;
  session.weather = scenario.weather;
  session.earth_orientation = scenario.earth_orientation;
  if (scenario.dock) {
    session.reference_attitude =
        io::ReferenceAttitudeDeg{scenario.attitude.heading_deg, scenario.attitude.pitch_deg, scenario.attitude.roll_deg};
  }
  return session;
}

std::string FrameFile(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  return name;
}

io::TruthFrameRecord TruthOf(const SimulatedFrame& frame, const std::string& file) {
  io::TruthFrameRecord record;
  record.index = frame.index;
  record.file = file;
  record.utc = frame.utc;
  record.stamp_error_s = static_cast<double>(frame.stamp_unix_ns - frame.utc_unix_ns) * 1e-9;
  record.focal_length_mm = frame.focal_length_mm;
  record.ship_attitude = {frame.ship_attitude.heading_rad * kRadToDeg, frame.ship_attitude.pitch_rad * kRadToDeg,
                          frame.ship_attitude.roll_rad * kRadToDeg};
  record.position = frame.position;
  record.mount_offset_arcsec = frame.mount_offset_rad / kArcsecToRad;
  record.flexure_arcsec = frame.flexure_deck_rad / kArcsecToRad;
  record.clouded = frame.clouded;
  record.false_objects = static_cast<int>(frame.render.false_objects.size());
  for (const TruthStar& star : frame.stars) {
    record.stars.push_back({star.hip, star.pixel.col_px, star.pixel.row_px, star.v_mag});
  }
  return record;
}

int WriteFolders(const ScenarioConfig& scenario, const StarCatalog& catalog, const std::string& out_dir) {
  io::TruthRun truth;
  truth.scenario = scenario.name;
  truth.dock = scenario.dock;
  truth.truth_refraction_model = RefractionModelName(scenario.truth_refraction_model);
  std::string error;
  if (!io::MakeDirectories(out_dir, &error)) throw Failure(error);
  for (std::size_t i = 0; i < scenario.sensors.size(); ++i) {
    const SimulatedSensorConfig& sensor = scenario.sensors[i];
    const SensorSimulator simulator(scenario, i, catalog);
    const std::string name = SensorIdName(sensor.sensor.id);
    io::FrameFolderWriter writer;
    if (!writer.Open(out_dir + "/" + name, SessionFor(scenario, sensor), !scenario.dock, &error)) throw Failure(error);
    io::TruthSensorRecord record;
    record.sensor = sensor.sensor.id;
    record.folder = name;
    record.true_installation = sensor.true_installation;
    record.R_deck_from_sensor = simulator.R_deck_from_sensor();
    ProgressBar progress(name, sensor.frames);
    long stars = 0;
    for (int k = 0; k < sensor.frames; ++k) {
      const SimulatedFrame frame = simulator.Frame(k);
      std::mt19937_64 rng = simulator.ImageRng(k);
      const RenderedFrame rendered = RenderFrame(frame.render, scenario.imaging, rng);
      const std::string file = FrameFile(k);
      // The camera's stamp, not the true time: what a real frame folder would hold.
      if (!writer.WriteFrame(file, frame.stamp_utc, scenario.exposure_s, &frame.position, rendered.image, &error)) {
        throw Failure(error);
      }
      record.frames.push_back(TruthOf(frame, file));
      stars += static_cast<long>(frame.stars.size());
      progress.Update(k + 1);
    }
    progress.Finish();
    if (!writer.Close(&error)) throw Failure(error);
    std::printf("%s: %d frames, %.1f stars per frame on average, in %s/%s\n", name.c_str(), sensor.frames,
                sensor.frames > 0 ? static_cast<double>(stars) / sensor.frames : 0.0, out_dir.c_str(), name.c_str());
    truth.sensors.push_back(std::move(record));
  }
  if (scenario.gyro.enabled) {
    double duration_s = 0.0;
    for (const SimulatedSensorConfig& sensor : scenario.sensors) {
      duration_s = std::max(duration_s, sensor.time_offset_s + sensor.frames / scenario.frame_rate_hz);
    }
    std::vector<AngularRateSample> rates;
    for (const GyroSample& g : SimulateGyro(scenario, duration_s + 0.5)) {
      rates.push_back({g.utc_unix_ns, g.omega_deck, g.sigma_rad_per_s * g.sigma_rad_per_s * Mat3::Identity()});
    }
    if (!io::WriteRateFile(out_dir + "/rates.csv", rates, &error)) throw Failure(error);
    std::printf("gyro: %zu angular-rate samples at %.0f Hz in %s/rates.csv\n", rates.size(), scenario.gyro.rate_hz,
                out_dir.c_str());
  }
  if (!io::WriteTruthFile(out_dir + "/truth.yaml", truth, &error)) throw Failure(error);
  std::printf("truth: %s/truth.yaml (for tests and benchmarks; the estimator never reads it)\n", out_dir.c_str());
  return 0;
}

int Publish(const ScenarioConfig& scenario, const StarCatalog& catalog, double rate, std::uint32_t domain,
            const std::string& profile, int wait_for_readers, bool prerender, int repeat) {
  dds::ParticipantOptions options;
  options.domain_id = domain;
  options.profile = profile;
  options.name = "astrodeck-simulate";
  const dds::Participant participant(options);
  // One raw-image writer per head, each in its head's partition (SensorPartition): a sensor
  // service subscribed to its own head's partition is never sent another head's frames.
  std::vector<std::unique_ptr<dds::Writer<msg::RawImage>>> images;
  for (const SimulatedSensorConfig& sensor : scenario.sensors) {
    images.push_back(std::make_unique<dds::Writer<msg::RawImage>>(
        participant, dds::topics::kRawImage, dds::SensorPartition(SensorIdName(sensor.sensor.id))));
  }
  dds::Writer<msg::ShipPosition> positions(participant, dds::topics::kShipPosition);
  dds::Writer<msg::Weather> weather(participant, dds::topics::kWeather);
  dds::Writer<msg::ReferenceAttitude> reference(participant, dds::topics::kReferenceAttitude);
  dds::Writer<msg::AngularRate> rates(participant, dds::topics::kAngularRate);

  std::vector<SensorSimulator> simulators;
  for (std::size_t i = 0; i < scenario.sensors.size(); ++i) simulators.emplace_back(scenario, i, catalog);
  if (wait_for_readers > 0) {
    // N readers in all: each head's writer counts the readers of its partition.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    auto matched = [&] {
      int count = 0;
      for (const auto& writer : images) count += writer->MatchedCount();
      return count;
    };
    while (matched() < wait_for_readers && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (matched() < wait_for_readers) {
      throw Failure("no " + std::to_string(wait_for_readers) + " raw-image reader(s) on domain " +
                    std::to_string(domain) + " within 30 s (" + std::to_string(matched()) + " matched)");
    }
  }

  // All frames of all sensors in time order.
  struct Event {
    double t_s;
    std::size_t sensor;
    int index;
  };
  std::vector<Event> events;
  for (std::size_t i = 0; i < simulators.size(); ++i) {
    for (int k = 0; k < scenario.sensors[i].frames; ++k) events.push_back({simulators[i].FrameTime(k), i, k});
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
  if (events.empty()) return 0;
  // One frame ready to go: its image and what the other topics need of it.
  struct Prepared {
    msg::RawImage image;
    std::int64_t utc_unix_ns = 0;
    SiteConfig position;
  };
  auto prepare = [&](const Event& event) {
    const SensorSimulator& simulator = simulators[event.sensor];
    const SimulatedFrame frame = simulator.Frame(event.index);
    std::mt19937_64 rng = simulator.ImageRng(event.index);
    const RenderedFrame rendered = RenderFrame(frame.render, scenario.imaging, rng);
    Prepared p;
    p.utc_unix_ns = frame.utc_unix_ns;
    p.position = frame.position;
    p.image.sensor_id(static_cast<std::uint32_t>(scenario.sensors[event.sensor].sensor.id));
    p.image.frame_seq(static_cast<std::uint64_t>(event.index));
    p.image.utc_unix_ns(frame.stamp_unix_ns);  // the camera's stamp
    p.image.exposure_s(scenario.exposure_s);
    dds::SetImage(rendered.image, &p.image);
    return p;
  };
  std::vector<Prepared> prepared;
  if (prerender) {
    double bytes = 0.0;
    for (const Event& event : events) {
      const CameraConfig& camera = scenario.sensors[event.sensor].sensor.camera;
      bytes += static_cast<double>(camera.width_px) * camera.height_px * (camera.bit_depth > 8 ? 2 : 1);
    }
    constexpr double kMaxPrerenderBytes = 4.0 * 1024 * 1024 * 1024;
    if (bytes > kMaxPrerenderBytes) {
      throw Failure("--prerender: " + std::to_string(events.size()) + " frames need " +
                    std::to_string(static_cast<long>(bytes / (1024 * 1024))) + " MiB, more than 4096 MiB; use --frames");
    }
    ProgressBar render_progress("render", static_cast<long>(events.size()));
    for (const Event& event : events) {
      prepared.push_back(prepare(event));
      render_progress.Update(static_cast<long>(prepared.size()));
    }
    render_progress.Finish();
  }
  // The ship's INS, when the scenario has one: its samples up to each frame go before it.
  std::vector<GyroSample> gyro = SimulateGyro(scenario, events.back().t_s + 0.5);
  std::size_t next_gyro = 0;

  auto wall_start = std::chrono::steady_clock::now();
  std::vector<bool> primed(images.size(), false);  // the head's first frame was acknowledged
  const double t_first = events.front().t_s;
  // One pass spans the frames plus one frame period; pass p is stamped p spans later.
  const double span_s = events.back().t_s - t_first + 1.0 / scenario.frame_rate_hz;
  double last_state_s = -1e9;
  long late = 0;
  ProgressBar progress("publish", static_cast<long>(events.size()) * repeat);
  for (int pass = 0; pass < repeat; ++pass) {
    const double shift_s = pass * span_s;
    const auto shift_ns = static_cast<std::int64_t>(std::llround(shift_s * 1e9));
    const bool last_pass = pass + 1 == repeat;
    next_gyro = 0;
    for (std::size_t e = 0; e < events.size(); ++e) {
      const Event& event = events[e];
      Prepared just_in_time;
      if (!prerender) just_in_time = prepare(event);
      Prepared& frame = prerender ? prepared[e] : just_in_time;
      const double t_s = event.t_s + shift_s;
      const std::int64_t utc_ns = frame.utc_unix_ns + shift_ns;

      const auto due = wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>((t_s - t_first) / rate));
      if (std::chrono::steady_clock::now() > due + std::chrono::milliseconds(50)) ++late;
      std::this_thread::sleep_until(due);

      if (t_s - last_state_s >= 1.0) {  // slow-changing state once per simulated second
        last_state_s = t_s;
        (void)weather.Write(dds::WeatherMsg(1, utc_ns, scenario.weather));
        if (scenario.dock) {
          (void)reference.Write(dds::ReferenceAttitudeMsg(1, utc_ns, ShipAttitudeAnglesFromDeg(scenario.attitude)));
        }
      }
      if (!scenario.dock || t_s - last_state_s == 0.0) {
        const double course = scenario.track.course_deg * kDegToRad;
        const Vec3 velocity_neu_mps(scenario.track.speed_mps * std::cos(course),
                                    scenario.track.speed_mps * std::sin(course), 0.0);
        (void)positions.Write(dds::ShipPositionMsg(1, utc_ns, frame.position, velocity_neu_mps));
      }
      for (; next_gyro < gyro.size() && gyro[next_gyro].t_s <= event.t_s; ++next_gyro) {
        const GyroSample& g = gyro[next_gyro];
        (void)rates.Write(dds::AngularRateMsg(
            1, {g.utc_unix_ns + shift_ns, g.omega_deck, g.sigma_rad_per_s * g.sigma_rad_per_s * Mat3::Identity()}));
      }
      const std::int64_t stamp_ns = frame.image.utc_unix_ns();
      const std::uint64_t seq = frame.image.frame_seq();
      frame.image.utc_unix_ns(stamp_ns + shift_ns);
      frame.image.frame_seq(seq + static_cast<std::uint64_t>(pass) * events.size());
      if (!images[event.sensor]->Write(frame.image)) std::fprintf(stderr, "astrodeck simulate: warning: frame %d not sent\n", event.index);
      if (wait_for_readers > 0 && !primed[event.sensor]) {
        // A head's first frame waits for every matched reader's acknowledgment. The writer
        // matching a reader does not mean the reader has matched the writer yet (discovery
        // is not symmetric): until it has, it drops what arrives, and at 50 Hz those frames
        // leave the KEEP_LAST 2 history before it can ask for them again. The stream's clock
        // then restarts from this frame.
        primed[event.sensor] = true;
        if (!images[event.sensor]->WaitForAcknowledgments(std::chrono::seconds(5))) {
          std::fprintf(stderr, "astrodeck simulate: warning: head %s's first frame was not acknowledged within 5 s\n",
                       SensorIdName(scenario.sensors[event.sensor].sensor.id));
        }
        wall_start = std::chrono::steady_clock::now() - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                            std::chrono::duration<double>((t_s - t_first) / rate));
      }
      frame.image.utc_unix_ns(stamp_ns);
      frame.image.frame_seq(seq);
      if (prerender && last_pass) frame.image.data(std::vector<std::uint8_t>{});  // sent for the last time: free it
      progress.Update(static_cast<long>(pass) * static_cast<long>(events.size()) + static_cast<long>(e + 1));
    }
  }
  progress.Finish();
  bool images_acknowledged = true;
  for (const auto& writer : images) images_acknowledged = writer->WaitForAcknowledgments(std::chrono::seconds(5)) && images_acknowledged;
  for (const bool acknowledged : {images_acknowledged,
                                  positions.WaitForAcknowledgments(std::chrono::seconds(2)),
                                  weather.WaitForAcknowledgments(std::chrono::seconds(2)),
                                  reference.WaitForAcknowledgments(std::chrono::seconds(2))}) {
    if (!acknowledged) std::fprintf(stderr, "astrodeck simulate: warning: not every reader acknowledged the last samples\n");
  }
  std::printf("published %zu frames from %zu sensors at %gx real time (%ld late by > 50 ms)\n",
              events.size() * static_cast<std::size_t>(repeat), simulators.size(), rate, late);
  return 0;
}

}  // namespace

int RunSimulate(const std::vector<std::string>& argv) {
  const ParsedArgs args("simulate", kOptions, argv);
  if (args.help()) {
    std::printf("usage: astrodeck simulate SCENARIO.yaml (--out DIR | --publish) [options]\n\n"
                "Scenarios: config/scenarios/paper-dock.yaml, config/scenarios/at-sea.yaml.\n\n%s",
                FormatOptions(kOptions).c_str());
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("simulate: expected one SCENARIO.yaml");
  const bool publish = args.Flag("publish");
  const auto out_dir = args.Value("out");
  if (publish == out_dir.has_value()) throw UsageError("simulate: give exactly one of --out DIR and --publish");
  const double rate = args.Number("rate", 0.01, 100.0).value_or(1.0);
  const auto domain = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  const auto frames_limit = args.Integer("frames", 1, 1000000);
  const int repeat = static_cast<int>(args.Integer("repeat", 1, 1000).value_or(1));
  if (repeat > 1 && !(publish && args.Flag("prerender"))) {
    throw UsageError("simulate: --repeat needs --publish --prerender (the rendered frames are played again)");
  }

  io::Loaded<ScenarioConfig> scenario = io::LoadScenarioConfig(args.positionals()[0]);
  if (!scenario.ok()) {
    std::fputs(scenario.ErrorText().c_str(), stderr);
    return 1;
  }
  if (frames_limit) {
    for (SimulatedSensorConfig& sensor : scenario.value.sensors) {
      sensor.frames = std::min(sensor.frames, static_cast<int>(*frames_limit));
    }
  }
  const std::string catalog_path = args.Value("catalog").value_or(app::DefaultCatalogPath());
  const io::Loaded<StarCatalog> catalog = io::LoadCatalog(catalog_path);
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  if (publish) {
    return Publish(scenario.value, catalog.value, rate, domain,
                   args.Value("dds-profile").value_or(dds::kParticipantProfile),
                   static_cast<int>(args.Integer("wait-for-readers", 0, 100).value_or(0)), args.Flag("prerender"),
                   repeat);
  }
  return WriteFolders(scenario.value, catalog.value, *out_dir);
}

}  // namespace astrodeck::cli
