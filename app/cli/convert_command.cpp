// `lvlin convert MODEL --out DIR [--inputs A,B] [--outputs C,D]`
//
// Reads a linear model in any form ImportLinearModel accepts (.mat, .json,
// a Matrix Market or CSV folder, an export folder), optionally keeps the
// sub-system from the named inputs to the named outputs (names or 1-based
// indices), and writes every export form into DIR: model.mat, model.json,
// mtx/, csv/ (lib/model_io.h). DIR appears complete or not at all
// (AtomicOutputDir); bad input exits with status 2 and writes nothing.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/command.h"
#include "lib/format_number.h"
#include "lib/linear_model_ops.h"
#include "lib/model_io.h"
#include "lib/output_dir.h"

namespace {

struct ConvertOptions {
  std::string model;
  std::string out;
  std::vector<std::string> inputs, outputs;
};

int RunConvert(const ConvertOptions& opt) {
  lvlin::LinearModel model = lvlin::ImportLinearModel(opt.model);
  if (!opt.inputs.empty() || !opt.outputs.empty())
    model = lvlin::SelectSubsystem(model, opt.inputs, opt.outputs, opt.model);
  // Refuse what an export form cannot hold before any output exists, in
  // terms of the file the user named (not of the staging folder).
  lvlin::CheckMatrixMarketRange(model, opt.model);
  lvlin::AtomicOutputDir out(opt.out, {opt.model});
  lvlin::ExportLinearModel(model, out.staging());
  out.Commit();
  std::cout << opt.out << ": " << lvlin::Counted(model.num_states(), "state") << ", "
            << lvlin::Counted(model.num_inputs(), "input") << ", " << lvlin::Counted(model.num_outputs(), "output")
            << (model.operating_point ? ", operating point" : "") << " (model.mat, model.json, mtx/, csv/)\n";
  return 0;
}

const bool registered_convert = lvlin::cli::RegisterCommand([](CLI::App& app) -> lvlin::cli::Handler {
  auto* sub = app.add_subcommand("convert", "Convert a linear model between .mat, JSON, Matrix Market and CSV");
  auto opt = std::make_shared<ConvertOptions>();
  sub->add_option("model", opt->model, "Model file or folder (.mat, .json, Matrix Market or CSV folder)")
      ->required();
  sub->add_option("--out", opt->out, "Output folder (replaced whole when the run succeeds)")->required();
  sub->add_option("--inputs", opt->inputs, "Keep only these inputs (names or 1-based indices)")->delimiter(',');
  sub->add_option("--outputs", opt->outputs, "Keep only these outputs (names or 1-based indices)")->delimiter(',');
  return {sub, [opt] { return RunConvert(*opt); }};
});

}  // namespace
