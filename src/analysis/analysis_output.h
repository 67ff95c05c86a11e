// Files and summary fields of the coating analysis, shared by `drumsim run` (online) and
// `drumsim analyze` (offline), so both write identical bytes for identical results.
//   tablets.csv      id,radius_m,surface_time_s,events,mean_circulation_s,events_debounced,
//                    mean_circulation_debounced_s,first_event_s,z_start_m,z_mean_m,z_end_m
//   alpha_trace.csv  t,id,alpha for analysis.alpha_trace_ids (the paper's Fig. 3)
//   repose.csv       t,angle_deg (profile line fit), diagnostics, where the spray zone sat
//   cov.csv          t,tau,T_s(t),sigma(t),CoV(t),fraction never sprayed
// Every file is written through AtomicFile. An empty CSV field means "undefined" (NaN).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "analysis/coating_analysis.h"

namespace drumsim {

// Writes the four CSV files into `dir` and adds the analysis fields to `summary`.
void write_analysis_outputs(const CoatingAnalysis& analysis, const std::string& dir,
                            nlohmann::json& summary);

// The summary fields alone (names in docs/analysis.md); NaN becomes null.
void add_analysis_summary(const CoatingAnalysis& analysis, const CoatingReport& report,
                          nlohmann::json& summary);

}  // namespace drumsim
