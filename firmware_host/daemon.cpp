#include "firmware_host/daemon.hpp"

#include "drivers/io/result_file.hpp"
#include "firmware_host/health_monitor.hpp"
#include "firmware_host/lidar_frontend_stage.hpp"
#include "firmware_host/state_machine.hpp"
#include "rt/mailbox.hpp"
#include "rt/monotonic_time.hpp"
#include "rt/thread_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <mutex>
#include <ostream>
#include <sstream>
#include <thread>

namespace galibr::firmware {

using drivers::can::Command;

namespace {

rt::ThreadConfig thread_config(const char* name, const ThreadSettings& s) {
  rt::ThreadConfig c;
  c.name = name;
  c.policy = s.policy;
  c.priority = s.priority;
  c.nice = s.nice;
  c.cpu = s.cpu;
  return c;
}

void fill_result(const CalibrationResult& r, bool from_store, StatusSnapshot* snap) {
  auto& res = snap->result;
  res = {};
  snap->quality = {};
  snap->fit = {};
  if (r.status != CalibrationStatus::kConverged) return;
  res.valid = true;
  res.from_store = from_store;
  const Mat4 T = r.T_camera_lidar.matrix();
  double R[9];
  for (int i = 0; i < 3; ++i) {
    res.translation_m[i] = T(i, 3);
    for (int j = 0; j < 3; ++j) R[3 * i + j] = T(i, j);
  }
  drivers::can::rpy_deg_from_rotation(R, res.rpy_deg);
  snap->quality.valid = true;
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  for (int i = 0; i < 3; ++i) {
    snap->quality.sigma_m[i] = r.sigma[i];
    snap->quality.sigma_deg[i] = r.sigma[3 + i] < 0 ? -1 : r.sigma[3 + i] * kDeg;
  }
  snap->fit.valid = true;
  const auto res_it = r.quality.find("residual_px");
  const auto inl_it = r.quality.find("inlier_ratio");
  snap->fit.residual_px = res_it == r.quality.end() ? -1 : res_it->second;
  snap->fit.inlier_pct = inl_it == r.quality.end() ? -1 : 100.0 * inl_it->second;
  snap->fit.lidar_frames = r.lidar_frames_used;
  snap->fit.camera_frames = r.camera_frames_used;
}

}  // namespace

struct Daemon::Impl {
  DaemonConfig config;
  std::unique_ptr<drivers::can::CanBus> bus;
  std::unique_ptr<LidarSource> lidar;
  std::unique_ptr<CameraSource> camera;
  std::unique_ptr<CalibrationEngine> engine;
  std::ostream& log;
  std::mutex log_mutex;  // start-up/shutdown messages only (never on a real-time path)

  rt::PoolChannel<ScanSlot> scans;
  rt::PoolChannel<FrameSlot> frames;
  rt::PoolChannel<SampleSlot> samples;   // LiDAR front-end thread -> calibration thread
  rt::SpscRing<Command> commands;
  rt::Mailbox<StatusSnapshot> mailbox;
  StageCounters lidar_counters, camera_counters;
  FrontendCounters frontend_counters;
  std::atomic<bool> frontend_ended{false};  // the LiDAR source ended and every scan was processed
  CanReporterCounters can_counters;
  std::atomic<bool> rt_degraded{false};
  std::atomic<bool> stop_sensors{false}, stop_frontend{false}, stop_calibration{false}, stop_can{false};
  std::atomic<bool> concluded{false};
  std::atomic<bool> persisted{false};
  std::atomic<int> final_state{0};

  CalibrationStore store;
  StoreLoadReport loaded;
  std::unique_ptr<LidarFrontendStage> frontend;  // built at start-up with all its memory

  Impl(const DaemonConfig& c, std::unique_ptr<drivers::can::CanBus> b, std::unique_ptr<LidarSource> l,
       std::unique_ptr<CameraSource> cam, std::unique_ptr<CalibrationEngine> e, std::ostream& out)
      : config(c),
        bus(std::move(b)),
        lidar(std::move(l)),
        camera(std::move(cam)),
        engine(std::move(e)),
        log(out),
        scans(static_cast<std::size_t>(c.scan_slots),
              [&](ScanSlot& s) { s.scan.points.reserve(c.max_points); }),
        frames(static_cast<std::size_t>(c.frame_slots),
               [&](FrameSlot& s) {
                 if (c.camera_width > 0 && c.camera_height > 0)
                   s.frame.image.create(c.camera_height, c.camera_width, c.camera_gray ? CV_8UC1 : CV_8UC3);
               }),
        samples(static_cast<std::size_t>(c.sample_slots), [&](SampleSlot& s) { reserve_sample(pipeline_config(), &s); }),
        commands(rt::next_power_of_two(static_cast<std::size_t>(c.command_slots))),
        store(c.state_dir) {
    if (lidar) frontend = std::make_unique<LidarFrontendStage>(scans, samples, gpinit::LidarFrontendConfig{},
                                                               pipeline_config(), frontend_counters);
  }

  // The pipeline caps the LiDAR samples are sized for (the calibrator's defaults).
  static CalibratorPipelineConfig pipeline_config() { return CalibratorConfig{}.pipeline; }

  void say(const std::string& line) {
    std::lock_guard<std::mutex> lock(log_mutex);
    log << "galibrd: " << line << std::endl;
  }

  void setup_thread(const char* name, const ThreadSettings& s) {
    const rt::ThreadReport r = rt::apply_thread_config(thread_config(name, s));
    if (s.policy == rt::SchedPolicy::kFifo && !r.fifo) rt_degraded.store(true);
    say(std::string("thread ") + r.text);
  }

  template <typename Source, typename Slot>
  void sensor_thread(const char* name, const ThreadSettings& settings, Source* source, rt::PoolChannel<Slot>& channel,
                     StageCounters& counters) {
    setup_thread(name, settings);
    try {
      source->open();
      say(std::string(name) + ": opened " + source->describe());
    } catch (const std::exception& e) {
      counters.open_failed.set(1);
      counters.ended.set(1);
      say(std::string(name) + ": cannot open source: " + e.what());
      return;
    }
    SensorStage<Source, Slot> stage(*source, channel, counters);
    const std::int64_t idle_end_ns = static_cast<std::int64_t>(config.end_when_idle_ms) * 1'000'000;
    std::int64_t last_item_ns = -1;
    while (!stop_sensors.load(std::memory_order_acquire)) {
      const PollResult r = stage.iterate(100'000'000);
      if (r == PollResult::kEnd) break;
      if (idle_end_ns <= 0) continue;
      const std::int64_t now = rt::monotonic_ns();
      if (r == PollResult::kData) last_item_ns = now;
      else if (last_item_ns >= 0 && now - last_item_ns > idle_end_ns) {
        say(std::string(name) + ": stream silent for " + std::to_string(config.end_when_idle_ms) +
            " ms: end of the replayed data");
        std::atomic_thread_fence(std::memory_order_release);  // items published before are seen with `ended`
        counters.ended.set(1);
        break;
      }
    }
    try {
      source->close();
    } catch (const std::exception& e) {
      say(std::string(name) + ": close: " + e.what());
    }
  }

  // Runs the LiDAR front end on every scan the receive thread completes. Ends when the LiDAR
  // source has ended and no scan is left (then the calibration thread may finish).
  void lidar_frontend_thread() {
    setup_thread("galibr-lidar-fe", config.lidar_frontend_thread);
    while (!stop_frontend.load(std::memory_order_acquire)) {
      const bool source_ended = lidar_counters.ended.get() != 0;
      std::atomic_thread_fence(std::memory_order_acquire);  // pairs with the fence before `ended` is set
      if (frontend->iterate()) continue;
      if (source_ended) {  // read before the empty poll: nothing can follow
        frontend_ended.store(true, std::memory_order_release);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  void can_thread() {
    setup_thread("galibr-can", config.can_thread);
    CanReporter reporter(*bus, mailbox, commands, can_counters);
    reporter.run(static_cast<std::int64_t>(config.can_period_ms) * 1'000'000, stop_can);
  }

  void calibration_thread() {
    setup_thread("galibr-calib", config.calibration_thread);
    StateMachine machine(config.auto_start);
    StreamMonitor lidar_mon, camera_mon;
    ClockOffsetEstimator clock;
    StatusSnapshot snap{};
    CalibrationResult live;        // concluded converged result of this run
    bool have_live = false;
    bool have_stored = loaded.loaded;
    CalibrationResult stored = loaded.calibration.result;
    bool persist_error = loaded.problem;
    bool finished = false;
    std::uint8_t result_counter = have_stored ? 1 : 0;
    std::uint8_t last_command = 0, command_counter = 0;
    std::uint32_t lidar_generation = 0;  // samples of older odometry generations are ignored
    std::uint64_t lidar_scans_seen = 0, camera_frames_seen = 0;  // completed by the sensor threads
    const bool with_lidar = lidar != nullptr, with_camera = camera != nullptr;

    while (!stop_calibration.load(std::memory_order_acquire)) {
      bool worked = false;
      Command command;
      while (commands.try_pop(&command)) {
        worked = true;
        const unsigned actions = machine.on_command(command);
        last_command = static_cast<std::uint8_t>(command);
        ++command_counter;
        say(std::string("command ") + drivers::can::to_string(command) + " -> " + to_string(machine.state()));
        if (actions & kActionResetEngine) {
          engine->reset();
          if (frontend) frontend->request_reset(++lidar_generation);
          finished = false;
          concluded.store(false);
        }
        if (actions & kActionDropLiveResult) {
          if (have_live) ++result_counter;
          have_live = false;
        }
        if (actions & kActionClearStore) {
          std::string error;
          if (!store.clear(&error)) {
            persist_error = true;
            say("clear: " + error);
          }
          if (have_stored) ++result_counter;
          have_stored = false;
        }
      }
      // End-of-data flags are read before draining, so that nothing published before them is missed.
      const bool lidar_done = !with_lidar || frontend_ended.load(std::memory_order_acquire);
      const bool camera_done = !with_camera || camera_counters.ended.get() != 0;
      std::atomic_thread_fence(std::memory_order_acquire);  // pairs with the fence before `ended` is set
      std::uint32_t idx;
      while (samples.try_receive(&idx)) {
        worked = true;
        SampleSlot& s = samples[idx];
        clock.add_lidar(s.scan_stamp_ns, s.host_ns);
        if (machine.feeding() && s.generation == lidar_generation) engine->add_lidar_sample(s.sample);
        samples.release(idx);
      }
      while (frames.try_receive(&idx)) {
        worked = true;
        FrameSlot& f = frames[idx];
        clock.add_camera(f.frame.stamp_ns, f.host_ns);
        if (machine.feeding()) {
          if (config.estimate_clock_offset && clock.known()) {
            const std::int64_t original = f.frame.stamp_ns;
            f.frame.stamp_ns -= clock.offset_ns();  // onto the LiDAR clock
            engine->add_frame(f.frame);
            f.frame.stamp_ns = original;
          } else {
            engine->add_frame(f.frame);
          }
        }
        frames.release(idx);
      }
      if (machine.stepping()) engine->step();
      const bool sources_done = (with_lidar || with_camera) && lidar_done && camera_done;
      if (sources_done && !finished && machine.feeding()) {
        say("end of data: finishing the calibration");
        engine->finish();
        finished = true;
      }
      if (machine.on_engine_state(engine->state())) {
        const CalibrationResult& r = engine->result();
        say(std::string("calibration concluded: ") + to_string(r.status) + " (" + r.reason + ")");
        if (r.status == CalibrationStatus::kConverged) {
          live = r;
          have_live = true;
          ++result_counter;
          StoredCalibration sc;
          sc.result = r;
          sc.rig = config.rig;
          sc.saved_unix_s = static_cast<std::int64_t>(std::time(nullptr));
          std::string error;
          if (store.save(sc, &error)) {
            stored = r;
            have_stored = true;
            persisted.store(true);
            say("persisted to " + store.file().string());
          } else {
            persist_error = true;
            say("persist failed: " + error);
          }
        }
        // Every concluded attempt, good or not, for the operator and for comparing with an offline
        // `galibr calibrate` run. It is never loaded back: only calibration.bin is (and only if converged).
        const auto attempt = store.file().parent_path() / "last_attempt.yaml";
        try {
          drivers::write_result_file(attempt, r);
          say("attempt written to " + attempt.string());
        } catch (const std::exception& e) {
          say(std::string("could not write ") + attempt.string() + ": " + e.what());
        }
        concluded.store(true);
      }

      // Health + snapshot. Liveness and rates are the sensor threads' (complete scans / frames),
      // not what this thread has consumed, which lags behind the front end and deferred work.
      const std::int64_t now = rt::monotonic_ns();
      for (const std::uint64_t n = lidar_counters.items.get() + scans.dropped(); lidar_scans_seen < n; ++lidar_scans_seen)
        lidar_mon.on_item(now);
      for (const std::uint64_t n = camera_counters.items.get() + frames.dropped(); camera_frames_seen < n;
           ++camera_frames_seen)
        camera_mon.on_item(now);
      lidar_mon.update(now, scans.dropped() + samples.dropped() + lidar_counters.source_dropped.get());
      camera_mon.update(now, frames.dropped() + camera_counters.source_dropped.get());
      auto& st = snap.status;
      st.state = to_wire(machine.state());
      st.progress_pct = machine.state() == DaemonState::kIdle ? 0 : engine->progress_pct();
      const CalibrationResult& current = engine->result();
      st.reason_code = static_cast<std::uint8_t>(
          machine.concluded() ? static_cast<int>(current.reason_code)
                              : static_cast<int>(have_stored ? ReasonCode::kNone : ReasonCode::kNotEnoughData));
      st.lidar_alive = lidar_mon.alive(now, config.lidar_timeout_ms * 1'000'000LL);
      st.camera_alive = camera_mon.alive(now, config.camera_timeout_ms * 1'000'000LL);
      st.lidar_dropping = lidar_mon.dropped_last_second() > 0;
      st.camera_dropping = camera_mon.dropped_last_second() > 0;
      st.stored_calib_valid = have_stored;
      st.persist_error = persist_error;
      st.rt_degraded = rt_degraded.load();
      st.result_counter = result_counter;
      st.last_command = last_command;
      st.command_counter = command_counter;
      auto& he = snap.health;
      he.lidar_rate_hz = lidar_mon.rate_hz();
      he.camera_rate_hz = camera_mon.rate_hz();
      he.lidar_dropped = static_cast<std::uint32_t>(std::min<std::uint64_t>(lidar_mon.dropped_last_second(), 254));
      he.camera_dropped = static_cast<std::uint32_t>(std::min<std::uint64_t>(camera_mon.dropped_last_second(), 254));
      he.clock_offset_known = clock.known();
      he.clock_offset_ms = clock.known() ? static_cast<double>(clock.offset_ns()) / 1e6 : 0;
      if (config.estimate_clock_offset)
        st.clock_offset_bad = st.lidar_alive && st.camera_alive &&
                              (!clock.known() || static_cast<double>(clock.jitter_ns()) / 1e6 > config.max_offset_jitter_ms);
      else
        st.clock_offset_bad = clock.known() && std::fabs(he.clock_offset_ms) > config.max_abs_offset_ms;
      if (have_live) fill_result(live, false, &snap);
      else if (have_stored) fill_result(stored, true, &snap);
      else fill_result(CalibrationResult{}, false, &snap);
      mailbox.write(snap);
      final_state.store(static_cast<int>(machine.state()));
      if (!worked) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
};

Daemon::Daemon(const DaemonConfig& config, std::unique_ptr<drivers::can::CanBus> bus, std::unique_ptr<LidarSource> lidar,
               std::unique_ptr<CameraSource> camera, std::unique_ptr<CalibrationEngine> engine, std::ostream& log)
    : impl_(std::make_unique<Impl>(config, std::move(bus), std::move(lidar), std::move(camera), std::move(engine), log)) {
  Impl& d = *impl_;
  d.loaded = d.store.load();
  for (const auto& note : d.loaded.notes) d.say("store: " + note);
  if (d.loaded.loaded) {
    const Mat4 T = d.loaded.calibration.result.T_camera_lidar.matrix();
    std::ostringstream os;
    os << "last good calibration" << (d.loaded.from_backup ? " (from backup)" : "") << ": t = [" << T(0, 3) << ", "
       << T(1, 3) << ", " << T(2, 3) << "] m, saved " << d.loaded.calibration.saved_unix_s << " (unix s), rig '"
       << d.loaded.calibration.rig << "'";
    d.say(os.str());
  }
  // Initial snapshot so the first CAN cycle already reports the stored calibration.
  StatusSnapshot snap{};
  snap.status.state = to_wire(DaemonState::kIdle);
  snap.status.stored_calib_valid = d.loaded.loaded;
  snap.status.persist_error = d.loaded.problem;
  if (d.loaded.loaded) fill_result(d.loaded.calibration.result, true, &snap);
  d.mailbox.write(snap);
  d.say("engine: " + std::string(d.engine->name()) + ", CAN: " + d.bus->describe() + ", LiDAR: " +
        (d.lidar ? d.lidar->describe() : std::string("none")) + ", camera: " +
        (d.camera ? d.camera->describe() : std::string("none")));
  if (config.lock_memory) {
    const rt::MemoryLockReport m = rt::lock_memory();
    if (!m.locked) d.rt_degraded.store(true);
    d.say(m.text);
  }
}

Daemon::~Daemon() = default;

DaemonSummary Daemon::run(const std::atomic<bool>& stop, const DaemonRunOptions& options) {
  Impl& d = *impl_;
  const std::int64_t start = rt::monotonic_ns();
  std::thread can([&] { d.can_thread(); });
  std::thread calib([&] { d.calibration_thread(); });
  std::thread lidar, lidar_frontend, camera;
  if (d.lidar) {
    lidar = std::thread([&] { d.sensor_thread("galibr-lidar", d.config.lidar_thread, d.lidar.get(), d.scans, d.lidar_counters); });
    lidar_frontend = std::thread([&] { d.lidar_frontend_thread(); });
  }
  if (d.camera)
    camera = std::thread(
        [&] { d.sensor_thread("galibr-camera", d.config.camera_thread, d.camera.get(), d.frames, d.camera_counters); });
  std::string why = "signal";
  for (;;) {
    if (stop.load()) break;
    if (options.exit_after_s > 0 && static_cast<double>(rt::monotonic_ns() - start) / 1e9 >= options.exit_after_s) {
      why = "--exit-after-seconds";
      break;
    }
    if (options.exit_when_done && d.concluded.load()) {
      why = "--exit-when-done";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  d.say("stopping (" + why + ")");
  d.stop_sensors.store(true);
  if (lidar.joinable()) lidar.join();
  if (camera.joinable()) camera.join();
  d.stop_frontend.store(true);
  if (lidar_frontend.joinable()) lidar_frontend.join();
  d.stop_calibration.store(true);
  calib.join();
  d.stop_can.store(true);
  can.join();
  DaemonSummary s;
  s.final_state = to_string(static_cast<DaemonState>(d.final_state.load()));
  s.can_ticks = d.can_counters.ticks.get();
  s.can_frames_sent = d.can_counters.frames_sent.get();
  s.commands_accepted = d.can_counters.commands_accepted.get();
  s.scans = d.lidar_counters.items.get();
  s.frames = d.camera_counters.items.get();
  s.scans_dropped = d.scans.dropped();
  s.samples_dropped = d.samples.dropped();
  s.scans_processed = d.frontend_counters.scans.get();
  s.frontend_mean_ms = s.scans_processed ? static_cast<double>(d.frontend_counters.busy_ns.get()) / 1e6 /
                                               static_cast<double>(s.scans_processed)
                                         : 0;
  s.frontend_max_ms = static_cast<double>(d.frontend_counters.max_scan_ns.get()) / 1e6;
  s.frames_dropped = d.frames.dropped();
  s.persisted = d.persisted.load();
  return s;
}

}  // namespace galibr::firmware
