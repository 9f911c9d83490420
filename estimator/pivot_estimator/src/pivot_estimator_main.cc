// pivot_estimator: online identification of the pivoted box's mass, CoM and grasp offsets
// (DESIGN §6) from the robot's sensors and kinematics, never from simulator ground truth.
//
//   reads  pivot/robot/state     RobotState     pivot.stream   (200 Hz: joints, wrist F/T)
//          pivot/control/status  ControlStatus  pivot.stream   (200 Hz: phase, vertex, base pose)
//          pivot/control/plan    PivotPlan      pivot.latched + pivot.event (box of each plan)
//   writes pivot/estimator/object ObjectEstimate pivot.stream  (every --update-every steps)
//
// DDS callbacks only copy the messages into an inbox; the service's Run thread (the worker)
// feeds them to the EstimatorPipeline in arrival order, which processes samples strictly in
// step order and runs Estimator::Update every --update-every steps of sim time, so the
// estimates depend on the data only, not on timing (lockstep runs and replays repeat).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <variant>

#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/estimatorPubSubTypes.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"
#include "pivot/pivot_estimator/idl_conversions.h"
#include "pivot/pivot_estimator/pipeline.h"
#include "pivot/robot_model/model.h"

namespace {

using namespace pivot::mesh;
using pivot::pivot_estimator::EstimateOutput;
using pivot::pivot_estimator::EstimatorPipeline;
using pivot::pivot_estimator::PipelineOptions;
using pivot::pivot_estimator::PlanInfo;
using pivot::pivot_estimator::StateInput;
using pivot::pivot_estimator::StatusInput;

struct ProcessOptions {
  PipelineOptions pipeline;
  std::string urdf;
  std::size_t max_inbox = 20000;  // messages waiting for the worker (100 s of 2 x 200 Hz)
};

class EstimatorService : public Service {
 public:
  explicit EstimatorService(ProcessOptions options) : options_(std::move(options)) {}

  void OnConfigure(ServiceContext& c) override {
    const std::string urdf = options_.urdf.empty() ? pivot::robot_model::DefaultUrdfPath() : options_.urdf;
    try {
      model_ = std::make_unique<pivot::robot_model::Model>(pivot::robot_model::LoadModel(urdf));
      options_.pipeline.on_note = [](const std::string& line) { spdlog::info("{}", line); };
      pipeline_ = std::make_unique<EstimatorPipeline>(*model_, options_.pipeline);
    } catch (const std::exception& e) {
      throw MeshError(e.what());
    }
    writer_ = &c.node.CreateWriter<pivot::estimator::ObjectEstimatePubSubType>("pivot/estimator/object",
                                                                              profile::kStream);
    auto matched = [](const char* topic) {
      ReaderEvents ev;
      ev.on_matched = [topic](int n) { spdlog::info("{}: {} writer(s) matched", topic, n); };
      ev.on_sample_lost = [this_topic = topic](int n) { spdlog::warn("{}: {} sample(s) lost", this_topic, n); };
      return ev;
    };
    c.node.CreateReader<pivot::robot::RobotStatePubSubType>(
        "pivot/robot/state", profile::kStream,
        [this](const pivot::robot::RobotState& m, const SampleMeta&) {
          StateInput s;
          pivot::pivot_estimator::FromIdl(m, &s);
          Push(std::move(s));
        },
        matched("pivot/robot/state"));
    c.node.CreateReader<pivot::control::ControlStatusPubSubType>(
        "pivot/control/status", profile::kStream,
        [this](const pivot::control::ControlStatus& m, const SampleMeta&) {
          StatusInput s;
          pivot::pivot_estimator::FromIdl(m, &s);
          Push(std::move(s));
        },
        matched("pivot/control/status"));
    // Plans: the latched reader gets the current plans when this process (re)starts; the
    // volatile one also matches a plan writer that uses the event profile.
    auto on_plan = [this](const pivot::control::PivotPlan& m, const SampleMeta&) {
      PlanInfo p;
      pivot::pivot_estimator::FromIdl(m, &p);
      Push(std::move(p));
    };
    c.node.CreateReader<pivot::control::PivotPlanPubSubType>("pivot/control/plan", profile::kLatched, on_plan,
                                                             matched("pivot/control/plan (latched)"));
    c.node.CreateReader<pivot::control::PivotPlanPubSubType>("pivot/control/plan", profile::kEvent, on_plan,
                                                             matched("pivot/control/plan (event)"));
    counters_.samples = &c.counters.Get("samples");
    counters_.rejected = &c.counters.Get("rejected");
    counters_.updates = &c.counters.Get("updates");
    counters_.skipped = &c.counters.Get("skipped");
    counters_.stale = &c.counters.Get("stale");
    counters_.unmatched = &c.counters.Get("unmatched");
    counters_.no_plan = &c.counters.Get("no_plan");
    counters_.inbox_dropped = &c.counters.Get("inbox_dropped");
  }

  int Run(ServiceContext& c) override {
    const auto& po = options_.pipeline;
    spdlog::info("window {} s, decimation {}, update every {} steps, grasp counts above {} N, inertia compensation {}",
                 po.estimator.window_duration_s, po.estimator.decimation, po.update_every,
                 po.adapter.min_grasp_force_n,
                 po.compensate_box_inertia ? "+-" + std::to_string(po.inertia_stencil_steps) + " steps" : "off");
    std::deque<Input> batch;
    std::vector<EstimateOutput> out;
    pivot::estimator::ObjectEstimate msg;
    while (!c.stop.stop_requested()) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait_for(lock, std::chrono::milliseconds(100),
                     [&] { return !inbox_.empty() || c.stop.stop_requested(); });
        batch.swap(inbox_);
      }
      // Readers of the estimates, logged as they change (at most every 100 ms here): discovery
      // completes on each side at its own time, and a volatile reader this writer has not
      // matched yet misses what is written now, however matched it looks from its own side.
      const int readers = writer_->MatchedReaders();
      if (readers != estimate_readers_) {
        spdlog::info("pivot/estimator/object: {} reader(s) matched", readers);
        estimate_readers_ = readers;
      }
      if (batch.empty()) continue;
      c.loop.BeginCycle();
      for (const Input& in : batch) {
        out.clear();
        if (const auto* s = std::get_if<StateInput>(&in)) {
          pipeline_->AddState(*s, &out);
        } else if (const auto* st = std::get_if<StatusInput>(&in)) {
          pipeline_->AddStatus(*st, &out);
        } else {
          pipeline_->AddPlan(std::get<PlanInfo>(in), &out);
        }
        for (const EstimateOutput& e : out) {
          pivot::pivot_estimator::ToIdl(e, &msg);
          writer_->Write(msg);
          last_ = e;
          have_last_ = true;
        }
      }
      batch.clear();
      c.loop.EndCycle();
      PublishCounters(c);
    }
    return 0;
  }

  void OnDeactivate(ServiceContext&) override {
    writer_->WaitForAcknowledgments(std::chrono::seconds(2));
    const auto& k = pipeline_->counters();
    spdlog::info("samples {}, rejected {}, updates {}, estimates {}, skipped {}, stale {}, unmatched {}",
                 k.samples, k.rejected, k.updates, k.estimates, k.skipped, k.stale, pipeline_->unmatched());
  }

 private:
  using Input = std::variant<StateInput, StatusInput, PlanInfo>;
  int estimate_readers_ = 0;

  void Push(Input in) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      inbox_.push_back(std::move(in));
      if (inbox_.size() > options_.max_inbox) {
        inbox_.pop_front();
        ++*counters_.inbox_dropped;
      }
    }
    cv_.notify_one();
  }

  void PublishCounters(ServiceContext& c) {
    const auto& k = pipeline_->counters();
    counters_.samples->store(k.samples);
    counters_.rejected->store(k.rejected);
    counters_.updates->store(k.updates);
    counters_.skipped->store(k.skipped);
    counters_.stale->store(k.stale);
    counters_.unmatched->store(pipeline_->unmatched());
    counters_.no_plan->store(k.no_plan);
    if (have_last_) {
      char detail[256];
      std::snprintf(detail, sizeof detail, "plan %s step %llu: M %.3f kg%s, CoM (%.3f, %.3f, %.3f)%s; %s",
                    last_.plan_id.c_str(), static_cast<unsigned long long>(last_.step), last_.params.mass,
                    last_.mass_observable ? "" : " (unobservable)", last_.params.com.x(), last_.params.com.y(),
                    last_.params.com.z(), last_.com_observable ? "" : " (unobservable)", last_.message.c_str());
      c.set_detail(detail);
    }
  }

  ProcessOptions options_;
  std::unique_ptr<pivot::robot_model::Model> model_;
  std::unique_ptr<EstimatorPipeline> pipeline_;
  Writer<pivot::estimator::ObjectEstimatePubSubType>* writer_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Input> inbox_;
  struct {
    std::atomic<uint64_t>* samples = nullptr;
    std::atomic<uint64_t>* rejected = nullptr;
    std::atomic<uint64_t>* updates = nullptr;
    std::atomic<uint64_t>* skipped = nullptr;
    std::atomic<uint64_t>* stale = nullptr;
    std::atomic<uint64_t>* unmatched = nullptr;
    std::atomic<uint64_t>* no_plan = nullptr;
    std::atomic<uint64_t>* inbox_dropped = nullptr;
  } counters_;
  EstimateOutput last_;
  bool have_last_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  // Ceres allocates its evaluation buffers per Solve; keep freed memory in the process instead
  // of returning it to the kernel (page faults were part of the Update tail, see
  // estimator/estimation/README.md).
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);

  CLI::App app{"pivot_estimator: Ceres identification of the box's mass, CoM and grasp offsets"};
  CommonOptions common;
  ProcessOptions options;
  auto& po = options.pipeline;
  AddCommonOptions(app, &common);
  app.add_option("--window", po.estimator.window_duration_s, "sliding window, seconds of sample time (default 2)");
  app.add_option("--update-every", po.update_every, "steps (5 ms samples) between estimator updates (default 20 = 10 Hz)");
  app.add_option("--decimation", po.estimator.decimation, "average each N consecutive samples (of one contact state) into one window sample (default 4)");
  app.add_option("--min-grasp-force", po.adapter.min_grasp_force_n,
                 "PHASE_GRASP samples count once both normal forces exceed this, N (default 10)");
  bool no_inertia = false;
  app.add_flag("--no-inertia-compensation", no_inertia,
               "feed the wrenches as measured (for quasi-static data); default: remove the box's inertial wrench");
  app.add_option("--inertia-stencil", po.inertia_stencil_steps,
                 "steps each side of the central differences of the box motion (default 8 = 40 ms)");
  app.add_option("--urdf", options.urdf, "robot model (default sim/models/hrp2.urdf)");
  CLI11_PARSE(app, argc, argv);
  po.compensate_box_inertia = !no_inertia;
  std::string why;
  if (!po.IsValid(&why)) {
    std::fprintf(stderr, "pivot_estimator: %s\n", why.c_str());
    return 1;
  }
  EstimatorService service(std::move(options));
  return RunService(service, common, "pivot_estimator");
}
