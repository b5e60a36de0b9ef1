// plan: what a job would produce and cost, without rendering it (jobs/plan.h).
#include <cstdio>
#include <memory>

#include "cmd/cli.h"
#include "common/error.h"
#include "common/parallel.h"
#include "jobs/plan.h"

namespace hogel::cmd {
namespace {

struct PlanArgs {
  std::string job, hogels, nodes;
  bool json = false, estimate = false;
  const CLI::Option* nodes_option = nullptr;
  Common common;
};

int RunPlan(const PlanArgs& a) {
  ThreadLimit limit(a.common.threads);
  if (a.nodes_option->count() > 0 && !a.estimate) {
    throw InputError("--nodes",
                     "is \"" + a.nodes +
                         "\", but it goes with --estimate (the node "
                         "counts an estimate is given for); add --estimate or leave it out");
  }
  std::optional<std::vector<int>> nodes;
  if (a.estimate) {
    nodes.emplace();
    const std::string text = a.nodes.empty() ? "1,4,16" : a.nodes;
    for (int64_t k : ParseInts("--nodes", text, 0, 1, 100000, "node counts, e.g. 1,4,16")) {
      nodes->push_back(int(k));
    }
  }
  const PlanReport report =
      MakePlanReport(LoadJob(a.job), ParseRect(a.hogels), nodes, a.common.threads);
  if (a.json) {
    std::printf("%s\n", PlanReportJson(report).dump(1).c_str());
  } else {
    std::printf("%s\n", FormatPlanReport(report).c_str());
  }
  if (!report.refused.empty()) {
    throw RuntimeError("`hogel run` would refuse this job: " + report.refused);
  }
  return 0;
}

}  // namespace

Command AddPlanCommand(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* plan = app.add_subcommand("plan", "Show what a job would produce, without rendering");
  plan->add_option("JOB", a->job, "job file (TOML)")->required();
  AddText(plan, "--hogels", &a->hogels, "plan only COL0,ROW0,COL1,ROW1 (half-open)");
  plan->add_flag("--json", a->json, "print the plan as JSON (stable keys)");
  plan->add_flag(
      "--estimate", a->estimate,
      "render a sample of hogels (in a temporary folder) to estimate wall time and output bytes");
  a->nodes_option =
      AddText(plan, "--nodes", &a->nodes,
              "with --estimate: node counts to estimate for, e.g. 1,4,16 (the default)");
  AddThreads(plan, &a->common);
  plan->footer(Footer(
      "  hogel plan jobs/duck.toml                 hogels, samples, bytes, memory\n"
      "  hogel plan jobs/duck-dpp.toml             DPP level, D, N^2, D/N^2 and Table 6.1\n"
      "  hogel plan jobs/duck-ortho.toml --json    orthogonal-plane savings, machine-readable\n"));
  return {plan, [a] { return RunPlan(*a); }};
}

}  // namespace hogel::cmd
