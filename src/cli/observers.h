// The observers a job attaches: trajectory writer, coating analysis, frame renderer. Each module
// contributes its observer here; nothing else in the CLI knows them.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "cli/job.h"
#include "sim/runner.h"

namespace drumsim {

class ObserverSet {
 public:
  void add(std::unique_ptr<RunObserver> o) { owned_.push_back(std::move(o)); }
  std::vector<RunObserver*> list() const {
    std::vector<RunObserver*> v;
    for (const auto& o : owned_) v.push_back(o.get());
    return v;
  }
  void finish(const Model& m, const State& s, const std::string& dir, nlohmann::json& summary) {
    for (auto& o : owned_) o->on_finish(m, s, dir, summary);
  }

 private:
  std::vector<std::unique_ptr<RunObserver>> owned_;
};

// `resuming`: the observers will be loaded from a checkpoint (files are reopened, not created).
ObserverSet make_observers(const Scene& scene, const Model& model, const std::string& dir,
                           const JobOptions& options, bool resuming);

}  // namespace drumsim
