// `trunkfes verify`: the model against published data.
#include <filesystem>
#include <iostream>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/study/study_settings.hpp>
#include <trunkfes/verification/verification.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {
namespace {
std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

void add_verify(CLI::App& app) {
  auto* cmd = app.add_subcommand("verify", "Check the seated model against published data: table and figures");
  struct Options {
    std::string model, study, out = "verification";  // empty: the built-in ones
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--model", o->model, "Model file (default: the built-in seated trunk-hip model)");
  cmd->add_option("--study", o->study,
                  "Study file whose [seated] section maps postures to the model (default: the reference study)");
  cmd->add_option("-o,--output", o->out, "Output folder (verification.csv and the figures)");
  cmd->callback([o] {
    const StudyDefinition study = read_study_or_builtin(o->study);
    Model model = load_model_or_builtin(o->model);
    apply_strength_profile(model, study);
    print_model_warnings(model.warnings);
    std::vector<std::filesystem::path> inputs;
    for (const std::string* f : {&o->model, &o->study})
      if (!f->empty()) inputs.emplace_back(*f);
    ResultsFolder folder(o->out, inputs);  // checked before the work; filled, then swapped in whole
    VerificationReport rep = verify_seated_model(model, make_study_setup(model, study));
    add_headline_checks(model, study, rep);
    const std::filesystem::path& dir = folder.staging();
    std::ostringstream csv;
    csv << "quantity,published,model,tolerance,verdict,accepted\n";
    int pass = 0, criteria = 0, failed = 0;
    for (const auto& c : rep.checks) {
      criteria += !c.reported;
      pass += c.pass && !c.reported;
      failed += c.fails();
      const char* verdict = c.reported ? "note" : c.pass ? "pass" : c.fails() ? "MISS" : "miss";
      csv << csv_cell(c.quantity) << "," << csv_cell(c.published) << "," << csv_cell(c.model) << "," << csv_cell(c.tolerance)
          << "," << verdict << "," << csv_cell(c.pass ? "" : c.accepted_miss) << "\n";
      // Verdict first so the column stays aligned whatever the quantity's length.
      std::cout << verdict << "  " << c.quantity << "\n"
                << "      model: " << c.model << "\n"
                << "      published: " << c.published << "; criterion: " << c.tolerance << "\n";
      if (!c.pass && !c.accepted_miss.empty()) std::cout << "      miss " << c.accepted_miss << "\n";
    }
    write_file_atomically(dir / "verification.csv", csv.str());
    for (const auto& f : rep.figures) write_line_plot(f.plot, dir / f.name);
    folder.commit();
    std::cout << pass << " of " << criteria << " checks pass (" << rep.checks.size() - static_cast<std::size_t>(criteria)
              << " more lines reported, not checked); table and " << rep.figures.size() << " figures (PNG, SVG) in "
              << folder.target().string() << "\n";
    // Exit status 3: everything was written, but an asserted check missed (1 is an error).
    if (failed > 0) {
      std::cout << failed << " asserted check" << (failed == 1 ? "" : "s") << " missed: exit status 3\n";
      throw CLI::RuntimeError(3);
    }
  });
}

}  // namespace trunkfes::cli
