#pragma once
// Timing QoS of the loop topics, derived from the scenario's delay model
// (design.md "The loop"). For a channel whose delay lies in [d_min, d_max] and
// whose writer publishes every T_s:
//
//   deadline = T_s + (d_max − d_min) + margin      (longest gap between two samples)
//   lifespan = d_max + margin                      (oldest a sample may be and still be used)
//
// The delay bounds come from the channel profiles p(t) = offset + a·sin(ω t + φ)
// on their window [onset, until) ∩ [0, duration), and 0 wherever the window
// does not cover the run (core/channels/profile.hpp). Pure functions: no DDS,
// no clock; the services apply the result to their DataWriter/DataReader QoS
// and log it.
//
// Inputs:  the scenario (sim.dt_s, sim.duration_s, channels.*_delay_s), margin_s
// Outputs: one TopicTiming per timed topic

#include "core/channels/profile.hpp"
#include "core/sim/scenario.hpp"

#include <string>
#include <vector>

namespace ptsurg::services {

/// Bounds of a delay over a run, s.
struct DelayBounds {
  double min_s = 0.0;
  double max_s = 0.0;
};

/// Bounds of one profile over [0, duration_s): offset ± |amplitude| on its window,
/// and 0 where the window does not cover the run.
DelayBounds profile_bounds(const core::channels::Profile& p, double duration_s);
/// Union over the joints of a two-joint profile.
DelayBounds profile_bounds(const core::channels::Profile2& p, double duration_s);

struct TopicTiming {
  std::string topic;       ///< DDS topic name
  double period_s = 0.0;   ///< T_s of its writer
  DelayBounds delay{};     ///< the channel delay the samples are subject to
  double margin_s = 0.0;
  double deadline_s = 0.0; ///< T_s + (d_max − d_min) + margin
  double lifespan_s = 0.0; ///< d_max + margin
};

/// deadline and lifespan of one channel. Throws std::invalid_argument when
/// period_s ≤ 0, margin_s < 0, or the bounds are not 0 ≤ min ≤ max (all finite).
TopicTiming topic_timing(const std::string& topic, double period_s, DelayBounds delay,
                         double margin_s);

/// The timed loop topics of a scenario, in loop order:
///   JointMeasurement  delay h(t)  (channels.output_delay_s)
///   StateEstimate     no channel delay
///   ActuatorCommand   delay τ(t)  (channels.input_delay_s)
///   GroundTruth       no channel delay
TopicTiming measurement_timing(const core::sim::Scenario& s, double margin_s);
TopicTiming estimate_timing(const core::sim::Scenario& s, double margin_s);
TopicTiming command_timing(const core::sim::Scenario& s, double margin_s);
TopicTiming ground_truth_timing(const core::sim::Scenario& s, double margin_s);
std::vector<TopicTiming> loop_timing(const core::sim::Scenario& s, double margin_s);

/// The timing of a loop topic's tap (idl/tap.idl), whose writer publishes a batch
/// every `every` periods: period every·T_s, the loop topic's delay bounds and margin,
/// so deadline = every·T_s + (d_max − d_min) + margin. (A monitor applies the
/// deadline only: a lifespan would discard batches it has not yet read.)
TopicTiming tap_timing(const TopicTiming& loop, const std::string& tap_topic, std::size_t every);

/// "ptsurg/joint_measurement: T_s 1 ms, delay [0, 50] ms -> deadline 53 ms, lifespan 52 ms"
std::string describe(const TopicTiming& t);

}  // namespace ptsurg::services
