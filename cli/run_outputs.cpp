#include "cli/run_outputs.hpp"

#include "cli/json_writer.hpp"
#include "core/sim/tuning.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace ptsurg::cli {
namespace {

using core::Vec2;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::unique_ptr<std::FILE, FileCloser> open_for_write(const std::filesystem::path& file) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.c_str(), "wb"));
  if (!f) throw std::runtime_error(fmt::format("cannot write {}: {}", file.string(), std::strerror(errno)));
  return f;
}

void flush(std::FILE* f, const fmt::memory_buffer& buf, const std::filesystem::path& file) {
  if (std::fwrite(buf.data(), 1, buf.size(), f) != buf.size())
    throw std::runtime_error(fmt::format("cannot write {}: {}", file.string(), std::strerror(errno)));
}

void close(std::unique_ptr<std::FILE, FileCloser> f, const std::filesystem::path& file) {
  std::FILE* raw = f.release();
  if (std::fclose(raw) != 0)
    throw std::runtime_error(fmt::format("cannot write {}: {}", file.string(), std::strerror(errno)));
}

void vec2(JsonWriter& j, const Vec2& v) {
  j.begin_array(true).value(v(0)).value(v(1)).end_array();
}

std::string cell(double v) {
  if (!std::isfinite(v)) return "n/a";
  return fmt::format("{:.4g}", v);
}

}  // namespace

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  auto f = open_for_write(file);
  fmt::memory_buffer buf;
  buf.append(text.data(), text.data() + text.size());
  flush(f.get(), buf, file);
  close(std::move(f), file);
}

void write_trace_csv(const std::filesystem::path& file, const core::sim::Trace& trace) {
  auto f = open_for_write(file);
  fmt::memory_buffer buf;
  const auto& cols = trace.columns();
  for (std::size_t c = 0; c < cols.size(); ++c) {
    if (c > 0) buf.push_back(',');
    buf.append(cols[c].data(), cols[c].data() + cols[c].size());
  }
  buf.push_back('\n');
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    for (std::size_t c = 0; c < trace.cols(); ++c) {
      if (c > 0) buf.push_back(',');
      fmt::format_to(std::back_inserter(buf), "{:.17g}", trace.at(r, c));
    }
    buf.push_back('\n');
    if (buf.size() > (1u << 20)) {
      flush(f.get(), buf, file);
      buf.clear();
    }
  }
  flush(f.get(), buf, file);
  close(std::move(f), file);
}

std::string metrics_json(const core::sim::Metrics& m, const RunProvenance& run) {
  JsonWriter j;
  j.begin_object();
  j.member("scenario", m.scenario);
  j.member("controller", m.controller);
  j.member("dt_s", m.dt_s);
  j.member("duration_s", m.duration_s);
  j.member("steps", static_cast<long long>(m.steps));

  // A diverged run (state beyond metrics.physical_*): its figures below are null.
  j.key("divergence").begin_object();
  j.member("diverged", m.diverged);
  j.member("t_s", m.diverged_at_s);
  j.member("reason", m.diverged_reason);
  j.end_object();

  j.key("settling_time_s").begin_object();
  j.member("max", m.settling_max_s);
  j.member("mean", m.settling_mean_s);
  j.key("per_event").begin_array();
  for (const auto& e : m.settling_per_event) {
    j.begin_object();
    j.member("t_s", e.t_s);
    j.member("settling_time_s", e.settling_time_s);
    j.member("settled", e.settled);
    j.member("overshoot_rad", e.overshoot_rad);
    j.end_object();
  }
  j.end_array();
  j.end_object();

  j.key("tracking").begin_object();
  j.key("rms_rad");
  vec2(j, m.tracking_rms_rad);
  j.key("max_abs_after_transient_rad");
  vec2(j, m.tracking_max_abs_after_transient_rad);
  j.key("theta_dot_max_abs_rad_s");
  vec2(j, m.theta_dot_max_abs_rad_s);
  j.end_object();

  j.key("effort").begin_object();
  j.key("rms");
  vec2(j, m.effort_rms);
  j.member("integral_u2", m.integral_u2);
  j.end_object();

  j.key("observer").begin_object();
  j.member("state_rms_error", m.observer_state_rms_error);
  j.key("sensor_fault_rms_error");
  vec2(j, m.sensor_fault_rms_error);
  j.end_object();

  j.key("faults").begin_array();
  for (const auto& f : m.faults) {
    j.begin_object();
    j.member("kind", f.kind);
    j.member("onset_s", f.onset_s);
    j.member("recovery_time_s", f.recovery_time_s);
    j.member("detection_latency_s", f.detection_latency_s);
    j.member("peak_error_rad", f.peak_error_rad);
    j.end_object();
  }
  j.end_array();

  j.key("prescribed_time").begin_array();
  for (const auto& p : m.prescribed_time) {
    j.begin_object();
    j.member("t0", p.t0_s);
    j.member("kind", p.kind);
    j.member("tp_s", p.tp_s);
    j.member("error_at_tp", p.error_at_tp);
    j.member("tracking_error_at_tp", p.tracking_error_at_tp);
    j.member("tracking_error_estimated_at_tp", p.tracking_error_estimated_at_tp);
    j.member("theta_error_at_tp", p.theta_error_at_tp);
    j.member("theta_dot_error_at_tp", p.theta_dot_error_at_tp);
    j.member("fs_error_at_tp", p.fs_error_at_tp);
    j.member("bound_rad", p.bound_rad);
    j.member("within_bound", p.within_bound);
    j.end_object();
  }
  j.end_array();

  j.key("alarms").begin_array();
  for (const auto& a : m.alarms) {
    j.begin_object();
    j.member("t_s", a.t_s);
    j.member("onset_s", a.onset_s);
    j.member("id", static_cast<std::uint64_t>(a.id));
    j.member("code", a.code);
    j.member("channel", a.channel);
    j.member("priority", a.priority);
    j.member("kind", a.kind);
    j.member("message", a.message);
    j.end_object();
  }
  j.end_array();

  j.key("holds").begin_array();
  for (const auto& h : m.holds) {
    j.begin_object();
    j.member("t_s", h.t_s);
    j.member("mode", h.mode);
    j.member("end_s", h.end_s);
    j.end_object();
  }
  j.end_array();

  j.key("runtime").begin_object();
  j.member("wall_s", m.wall_s);
  j.member("us_per_step", m.us_per_step);
  j.end_object();

  j.key("run").begin_object();
  j.member("ptsurg_version", PTSURG_VERSION);
  j.member("scenario_file", run.scenario_file);
  j.key("overrides").begin_array(true);
  for (const auto& o : run.overrides) j.value(o);
  j.end_array();
  j.end_object();

  j.end_object();
  return j.str() + "\n";
}

double ratio(double baseline, double proposed) {
  if (!(std::isfinite(baseline) && std::isfinite(proposed) && proposed > 0.0 && baseline >= 0.0))
    return std::nan("");
  return baseline / proposed;
}

namespace {

const ComparedRun* find_run(const std::vector<ComparedRun>& runs, const std::string& name) {
  for (const auto& r : runs)
    if (r.controller == name) return &r;
  return nullptr;
}

struct Ratios {
  double settling_max, settling_mean, settling_max_fault_free, settling_mean_fault_free, effort_rms,
      integral_u2;
};

/// A diverged run has no ratio (its figures are NaN, ratio() gives NaN).
Ratios ratios(const ComparedRun& baseline, const ComparedRun& proposed) {
  const auto& b = baseline.metrics;
  const auto& p = proposed.metrics;
  return {ratio(b.settling_max_s, p.settling_max_s),
          ratio(b.settling_mean_s, p.settling_mean_s),
          ratio(baseline.fault_free.settling_max_s, proposed.fault_free.settling_max_s),
          ratio(baseline.fault_free.settling_mean_s, proposed.fault_free.settling_mean_s),
          ratio(b.effort_rms.norm(), p.effort_rms.norm()),
          ratio(b.integral_u2, p.integral_u2)};
}

double recovery(const core::sim::Metrics& m, std::size_t i) {
  return i < m.faults.size() ? m.faults[i].recovery_time_s : std::nan("");
}

constexpr const char* kProposed = "ptftc";

}  // namespace

std::string comparison_json(const std::vector<ComparedRun>& runs, const RunProvenance& run) {
  JsonWriter j;
  j.begin_object();
  j.member("scenario", runs.empty() ? std::string() : runs.front().metrics.scenario);
  j.member("scenario_file", run.scenario_file);
  j.key("overrides").begin_array(true);
  for (const auto& o : run.overrides) j.value(o);
  j.end_array();
  j.member("proposed", kProposed);
  j.key("controllers").begin_array(true);
  for (const auto& r : runs) j.value(r.controller);
  j.end_array();

  j.key("faults").begin_array();
  if (!runs.empty())
    for (const auto& f : runs.front().metrics.faults)
      j.begin_object().member("kind", f.kind).member("onset_s", f.onset_s).end_object();
  j.end_array();

  j.key("summary").begin_object();
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    j.key(r.controller).begin_object();
    j.member("metrics_file", r.controller + "/metrics.json");
    j.member("diverged", m.diverged);
    j.member("diverged_reason", m.diverged_reason);
    j.member("settling_time_max_s", m.settling_max_s);
    j.member("settling_time_mean_s", m.settling_mean_s);
    j.key("fault_free").begin_object();
    j.member("metrics_file", r.controller + "/fault_free_metrics.json");
    j.member("diverged", r.fault_free.diverged);
    j.member("settling_time_max_s", r.fault_free.settling_max_s);
    j.member("settling_time_mean_s", r.fault_free.settling_mean_s);
    j.member("integral_u2", r.fault_free.integral_u2);
    j.key("tracking_rms_rad");
    j.begin_array(true).value(r.fault_free.tracking_rms_rad(0)).value(r.fault_free.tracking_rms_rad(1)).end_array();
    j.end_object();
    j.key("effort_rms");
    j.begin_array(true).value(m.effort_rms(0)).value(m.effort_rms(1)).end_array();
    j.member("effort_rms_norm", m.effort_rms.norm());
    j.member("integral_u2", m.integral_u2);
    j.key("tracking_rms_rad");
    j.begin_array(true).value(m.tracking_rms_rad(0)).value(m.tracking_rms_rad(1)).end_array();
    j.key("recovery_time_s").begin_array(true);
    for (const auto& f : m.faults) j.value(f.recovery_time_s);
    j.end_array();
    j.member("wall_s", m.wall_s);
    j.end_object();
  }
  j.end_object();

  // The paper's ratios: baseline / proposed (> 1 means the proposed controller is better).
  j.key("ratios_vs_proposed").begin_object();
  if (const ComparedRun* proposed = find_run(runs, kProposed)) {
    for (const auto& r : runs) {
      if (r.controller == kProposed) continue;
      const Ratios q = ratios(r, *proposed);
      j.key(r.controller).begin_object();
      j.member("settling_time_max", q.settling_max);
      j.member("settling_time_mean", q.settling_mean);
      j.member("settling_time_max_fault_free", q.settling_max_fault_free);
      j.member("settling_time_mean_fault_free", q.settling_mean_fault_free);
      j.member("effort_rms", q.effort_rms);
      j.member("integral_u2", q.integral_u2);
      j.end_object();
    }
  }
  j.end_object();

  j.end_object();
  return j.str() + "\n";
}

std::string comparison_table(const std::vector<ComparedRun>& runs) {
  std::string out;
  constexpr int kLabel = 40, kCol = 14;
  const auto row = [&](const std::string& label, const std::vector<std::string>& cells) {
    out += fmt::format("{:<{}}", label, kLabel);
    for (const auto& c : cells) out += fmt::format("{:>{}}", c, kCol);
    out += '\n';
  };
  const auto metric_row = [&](const std::string& label, auto get) {
    std::vector<std::string> cells;
    for (const auto& r : runs) cells.push_back(cell(get(r.metrics)));
    row(label, cells);
  };

  std::vector<std::string> names;
  for (const auto& r : runs) names.push_back(r.controller);
  const auto rule = [&] { out += std::string(kLabel + kCol * runs.size(), '-') + '\n'; };
  const auto ff_row = [&](const std::string& label, auto get) {
    std::vector<std::string> cells;
    for (const auto& r : runs) cells.push_back(cell(get(r.fault_free)));
    row(label, cells);
  };
  const auto diverged_row = [&](const std::string& label, bool fault_free) {
    std::vector<std::string> cells;
    for (const auto& r : runs) cells.push_back((fault_free ? r.fault_free : r.metrics).diverged ? "DIVERGED" : "no");
    row(label, cells);
  };
  row(runs.empty() ? "" : "scenario " + runs.front().metrics.scenario, names);
  rule();
  diverged_row("diverged, faults on", false);
  diverged_row("diverged, fault-free", true);
  metric_row("settling max, faults on (s)", [](const auto& m) { return m.settling_max_s; });
  metric_row("settling mean, faults on (s)", [](const auto& m) { return m.settling_mean_s; });
  ff_row("settling max, fault-free (s)", [](const auto& m) { return m.settling_max_s; });
  ff_row("settling mean, fault-free (s)", [](const auto& m) { return m.settling_mean_s; });
  metric_row("overshoot max (rad)", [](const auto& m) {
    if (m.diverged) return std::nan("");
    double o = 0.0;
    for (const auto& e : m.settling_per_event) o = std::max(o, e.overshoot_rad);
    return o;
  });
  metric_row("effort rms joint 1 (N m)", [](const auto& m) { return m.effort_rms(0); });
  metric_row("effort rms joint 2 (N m)", [](const auto& m) { return m.effort_rms(1); });
  metric_row("integral |u|^2 dt (N^2 m^2 s)", [](const auto& m) { return m.integral_u2; });
  metric_row("tracking rms joint 1 (rad)", [](const auto& m) { return m.tracking_rms_rad(0); });
  metric_row("tracking rms joint 2 (rad)", [](const auto& m) { return m.tracking_rms_rad(1); });
  ff_row("tracking rms j1, fault-free (rad)", [](const auto& m) { return m.tracking_rms_rad(0); });
  ff_row("tracking rms j2, fault-free (rad)", [](const auto& m) { return m.tracking_rms_rad(1); });
  metric_row("objective J of ptsurg tune", [](const auto& m) {
    return core::sim::objective_of(m, core::sim::TuneOptions{});
  });
  metric_row("max |theta_dot| (rad/s)", [](const auto& m) { return m.theta_dot_max_abs_rad_s.maxCoeff(); });
  if (!runs.empty()) {
    // Fault records from the first run that has them (a diverged run has none).
    const std::vector<core::sim::FaultRecord>* faults = &runs.front().metrics.faults;
    for (const auto& r : runs)
      if (!r.metrics.diverged) {
        faults = &r.metrics.faults;
        break;
      }
    for (std::size_t i = 0; i < faults->size(); ++i)
      metric_row(fmt::format("recovery {} @ {:g} s (s)", (*faults)[i].kind, (*faults)[i].onset_s),
                 [i](const auto& m) { return recovery(m, i); });
  }
  if (const ComparedRun* proposed = find_run(runs, kProposed)) {
    rule();
    const auto ratio_row = [&](const std::string& label, double Ratios::*field) {
      std::vector<std::string> cells;
      for (const auto& r : runs)
        cells.push_back(r.controller == kProposed ? "-" : cell(ratios(r, *proposed).*field));
      row(label, cells);
    };
    ratio_row(fmt::format("settling max ratio, faults (x/{})", kProposed), &Ratios::settling_max);
    ratio_row(fmt::format("settling mean ratio, faults (x/{})", kProposed), &Ratios::settling_mean);
    ratio_row(fmt::format("settling max ratio, no fault (x/{})", kProposed), &Ratios::settling_max_fault_free);
    ratio_row(fmt::format("settling mean ratio, no fault (x/{})", kProposed), &Ratios::settling_mean_fault_free);
    ratio_row(fmt::format("effort rms ratio (x/{})", kProposed), &Ratios::effort_rms);
    ratio_row(fmt::format("effort ratio int u^2 (x/{})", kProposed), &Ratios::integral_u2);
  }
  for (const auto& r : runs) {
    if (r.metrics.diverged) out += fmt::format("{} diverged (faults on): {}\n", r.controller, r.metrics.diverged_reason);
    if (r.fault_free.diverged) out += fmt::format("{} diverged (fault-free): {}\n", r.controller, r.fault_free.diverged_reason);
  }
  return out;
}

}  // namespace ptsurg::cli
