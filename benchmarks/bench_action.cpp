// The round trip of a FollowJointTrajectory goal through ROS 2's action wire (rmw_fastrtps_cpp's
// mapping): send_goal -> accepted (the goal's answer), then get_result -> the result, against
// afford_sim_controller's server with a one-point trajectory that ends at once. Two clients:
// afford's ActionClient (the reach planner's) and a plain Fast DDS one (tests/support/raw_action.hpp).
// Between participants of one process, through the transports (Fast DDS's intra-process delivery
// off, so shared memory as between processes). The controller runs at 1 kHz: a result waits at
// most 1 ms for its control period.
//   bench_action --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <thread>

#include "afford/dds/action.hpp"
#include "afford/dds/follow_joint_trajectory.hpp"
#include "afford/sim_controller/sim_controller_node.hpp"
#include "raw_action.hpp"

namespace {

using Action = afford::dds::FollowJointTrajectoryAction;
using Clock = std::chrono::steady_clock;
constexpr int kDomain = 97;
const char* kAction = "/bench_controller/follow_joint_trajectory";

afford::dds::NodeOptions node_options() {
  afford::dds::NodeOptions o;
  o.participant.domain_id = kDomain;
  o.participant.intraprocess = false;
  o.status_period = 0.0;
  return o;
}

// The controller, shared by the benchmarks (one per process).
afford::sim_controller::SimControllerNode& controller() {
  static afford::sim_controller::SimControllerParams params = [] {
    afford::sim_controller::SimControllerParams p;
    p.action = kAction;
    p.rate = 1000.0;
    return p;
  }();
  static afford::sim_controller::SimControllerNode node(params, node_options());
  static std::thread runner([] { node.run(); });
  return node;
}

// A goal that holds l_elbow where the ready configuration puts it: it ends at the next period.
Action::Goal hold_goal() {
  const auto ready = afford::robot::ready_positions();
  Action::Goal g;
  g.trajectory().joint_names({"l_elbow"});
  g.trajectory().points().resize(1);
  g.trajectory().points()[0].positions({ready.positions[2]});
  return g;
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

template <class Wait>
void wait_for(Wait ready, benchmark::State& state) {
  const auto until = Clock::now() + std::chrono::seconds(30);
  while (!ready() && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  if (!ready()) state.SkipWithError("the client did not match the controller within 30 s");
}

// Goals sent one after another: `send(id)` answers whether the goal was accepted, `result(id)`
// whether it succeeded. The iteration's time is the whole round trip; the counters split it.
template <class Send, class Result>
void round_trips(benchmark::State& state, Send send, Result result) {
  double accept_ms = 0.0, result_ms = 0.0;
  for (auto _ : state) {
    const auto id = afford::dds::random_goal_id();
    const auto t0 = Clock::now();
    const bool accepted = send(id, t0 + std::chrono::seconds(10));
    const auto t1 = Clock::now();
    const bool succeeded = accepted && result(id, t1 + std::chrono::seconds(10));
    const auto t2 = Clock::now();
    if (!succeeded) {
      state.SkipWithError("a goal was not accepted or did not succeed");
      break;
    }
    accept_ms += ms(t1 - t0);
    result_ms += ms(t2 - t1);
    state.SetIterationTime(std::chrono::duration<double>(t2 - t0).count());
  }
  state.counters["accept_ms"] = benchmark::Counter(accept_ms, benchmark::Counter::kAvgIterations);
  state.counters["result_ms"] = benchmark::Counter(result_ms, benchmark::Counter::kAvgIterations);
}

void BM_ActionRoundTrip_Afford(benchmark::State& state) {
  controller();
  afford::dds::Participant participant(node_options().participant);
  afford::dds::ActionClient<Action> client(participant, kAction);
  wait_for([&] { return client.server_ready(); }, state);
  const Action::Goal goal = hold_goal();
  round_trips(
      state,
      [&](const afford::dds::GoalId& id, Clock::time_point deadline) {
        const auto answer = client.send_goal(id, goal, deadline);
        return answer && answer->accepted;
      },
      [&](const afford::dds::GoalId& id, Clock::time_point deadline) {
        const auto outcome = client.get_result(id, deadline);
        return outcome && outcome->status == afford::dds::GoalStatus::Succeeded;
      });
}
BENCHMARK(BM_ActionRoundTrip_Afford)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(200);

void BM_ActionRoundTrip_RawFastDds(benchmark::State& state) {
  controller();
  afford::test::raw::Peer peer(afford::dds::resolve_qos_file(""), "shm_udp", kDomain);
  afford::test::raw::Client client(peer, kAction);
  wait_for([&] { return client.ready(); }, state);
  const Action::Goal goal = hold_goal();
  round_trips(
      state,
      [&](const afford::dds::GoalId& id, Clock::time_point deadline) {
        const auto answer = client.send_goal(id, goal, deadline);
        return answer && answer->accepted();
      },
      [&](const afford::dds::GoalId& id, Clock::time_point deadline) {
        const auto outcome = client.get_result(id, deadline);
        return outcome && outcome->status() == 4;  // STATUS_SUCCEEDED
      });
}
BENCHMARK(BM_ActionRoundTrip_RawFastDds)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(200);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  // The controller's thread and participants live until the process ends.
  std::fflush(stdout);
  std::_Exit(0);
}
