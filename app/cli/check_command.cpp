// `lvlin check CASE.toml`: validates a case file without running it.
//
// Reads the case with every check the run would apply (syntax, keys, types,
// physical values, table order, CSV data, unknown keys, signal names) and
// prints "CASE: ok" and a short summary, exit 0. Bad input: the message
// "lvlin: error: file:line: key: problem" and exit 2. Writes no file.
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/command.h"
#include "app/case_file.h"
#include "lib/format_number.h"

namespace {

struct CheckOptions {
  std::string case_file;
};

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string Sci(double v) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(3) << v;
  return s.str();
}

int RunCheck(const CheckOptions& opts) {
  const lvlin::CaseFile case_file = lvlin::LoadCaseFile(opts.case_file);
  const lvlin::VehicleCase& c = case_file.vehicle;
  const lvlin::AnalysisRequest& a = case_file.analysis;
  const double t = a.flight_time;
  const double rad2deg = 180.0 / std::numbers::pi;
  std::cout << opts.case_file << ": ok\n";
  std::cout << "  case        " << c.name << ", flight time " << Fixed(t, 2) << " s ("
            << lvlin::ToString(a.reference) << " reference)\n";
  // The single nozzle, or each of several (name-prefixed lines).
  std::vector<lvlin::NozzleAssemblyParams> nozzles = c.nozzles;
  if (nozzles.empty()) nozzles.push_back({"", c.nozzle, c.thrust, c.pistons});
  double thrust = 0;
  for (const auto& n : nozzles) thrust += n.thrust.thrust(t);
  std::cout << "  vehicle     mass " << Fixed(c.mass.mass(t), 0) << " kg, CG station "
            << Fixed(c.mass.cg_station(t), 3) << " m, thrust " << Fixed(thrust, 0) << " N"
            << (nozzles.size() > 1 ? " (" + std::to_string(nozzles.size()) + " nozzles)" : std::string()) << "\n";
  for (const auto& n : nozzles) {
    const std::string pre = n.name.empty() ? "" : n.name + ".";
    std::cout << "  " << pre << "nozzle      pivot station " << Fixed(n.nozzle.pivot_station, 3) << " m";
    if (n.nozzle.pivot_y != 0 || n.nozzle.pivot_z != 0)
      std::cout << " (y " << Fixed(n.nozzle.pivot_y, 3) << ", z " << Fixed(n.nozzle.pivot_z, 3) << " m)";
    std::cout << ", mass " << Fixed(n.nozzle.mass, 1) << " kg, pivot stiffness "
              << Fixed(n.nozzle.stiffness_pitch, 0) << " / " << Fixed(n.nozzle.stiffness_yaw, 0) << " N m/rad";
    if (!n.name.empty()) std::cout << ", thrust " << Fixed(n.thrust.thrust(t), 0) << " N";
    std::cout << "\n";
    for (int i = 0; i < 2; ++i) {
      const auto& p = n.pistons[static_cast<size_t>(i)];
      std::cout << "  " << pre << "piston" << i + 1 << "     length " << Fixed((p.attach - p.anchor).norm(), 3)
                << " m, rod stiffness " << Sci(p.rod_stiffness) << " N/m, loop gains "
                << Fixed(p.loop.position_gain, 2) << " 1/s, " << Sci(p.loop.rate_gain) << " N s/m";
      if (p.loop.integral_gain > 0) std::cout << ", integral " << Fixed(p.loop.integral_gain, 2) << " 1/s^2";
      std::cout << "\n";
    }
  }
  if (!c.aero.slices.empty()) {
    std::cout << "  aero        " << (c.aero.enabled ? "" : "off, ") << c.aero.slices.size()
              << " slices, stations " << Fixed(c.aero.slices.front().station, 3) << " to "
              << Fixed(c.aero.slices.back().station, 3) << " m\n";
  } else {
    std::cout << "  aero        " << (c.aero.enabled ? "whole vehicle" : "off") << ", "
              << c.aero.cn_alpha.size() << " Mach points\n";
  }
  std::cout << "  gnc         " << (c.gnc.enabled ? "on" : "off") << ", pitch controller order "
            << c.gnc.pitch.CheckedOrder({}) << (c.gnc.pitch.scheduled() ? " (scheduled)" : "")
            << ", yaw order " << c.gnc.yaw.CheckedOrder({}) << (c.gnc.yaw.scheduled() ? " (scheduled)" : "") << "\n";
  std::cout << "  environment atmosphere "
            << (c.environment.atmosphere.is_standard() ? "US 1976" : "site table") << ", wind "
            << (c.environment.wind.calm() ? "calm" : "profile") << ", gust ";
  if (const auto& g = c.environment.wind.gust())
    std::cout << Fixed(g->amplitude_m_s, 1) << " m/s at " << Fixed(g->center_altitude_m, 0) << " m";
  else
    std::cout << "none";
  std::cout << "\n  launch      azimuth " << Fixed(c.launch.azimuth * rad2deg, 1) << " deg\n";
  auto count = [](std::size_t n, const char* noun, const char* plural = "") {
    return lvlin::Counted(static_cast<long long>(n), noun, plural);
  };
  std::cout << "  analysis    " << count(a.inputs.size(), "input") << ", "
            << count(a.outputs.size(), "output") << ", " << count(a.openings.size(), "opening")
            << ", " << count(a.bode.size(), "Bode pair") << ", " << count(a.loops.size(), "loop")
            << ", " << count(static_cast<std::size_t>(a.freq_points), "frequency", "frequencies") << " from "
            << Fixed(a.freq_min_hz, 3) << " to " << Fixed(a.freq_max_hz, 1)
            << " Hz\n";
  return 0;
}

const bool registered_check = lvlin::cli::RegisterCommand([](CLI::App& app) -> lvlin::cli::Handler {
  auto* sub = app.add_subcommand("check", "Validate a case file without running it");
  auto opts = std::make_shared<CheckOptions>();
  sub->add_option("case", opts->case_file, "case file (TOML)")->required();
  return {sub, [opts] { return RunCheck(*opts); }};
});

}  // namespace
