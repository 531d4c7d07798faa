#include "lib/signals.h"

#include <algorithm>
#include <stdexcept>

#include "lib/closest_names.h"
#include "lib/errors.h"

namespace lvlin {

int SignalRegistry::Add(std::string name, std::string unit, std::string description, SignalUse use) {
  if (index_.count(name) || groups_.count(name))
    throw std::logic_error("signal registered twice: " + name);
  const int id = size();
  index_.emplace(name, id);
  specs_.push_back({std::move(name), std::move(unit), std::move(description), use});
  return id;
}

void SignalRegistry::AddGroup(std::string name, std::vector<int> members) {
  if (index_.count(name) || groups_.count(name))
    throw std::logic_error("signal registered twice: " + name);
  for (int m : members)
    if (m < 0 || m >= size()) throw std::logic_error("signal group member out of range: " + name);
  group_names_.push_back(name);
  groups_.emplace(std::move(name), std::move(members));
}

const std::vector<int>& SignalRegistry::group_members(const std::string& name) const { return groups_.at(name); }

std::optional<int> SignalRegistry::Find(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::vector<int> SignalRegistry::Resolve(std::string_view name) const {
  if (auto id = Find(name)) return {*id};
  if (auto it = groups_.find(std::string(name)); it != groups_.end()) return it->second;
  std::vector<std::string> known;
  for (const auto& s : specs_) known.push_back(s.name);
  for (const auto& [g, _] : groups_) known.push_back(g);
  throw InputError("unknown signal '" + std::string(name) + "'" + ClosestKnownHint(name, known));
}

std::vector<int> SignalRegistry::ResolveInjectable(std::string_view name, std::string_view role) const {
  std::vector<int> ids = Resolve(name);
  for (int id : ids) {
    const SignalSpec& s = specs_[static_cast<size_t>(id)];
    if (s.use != SignalUse::kReadout) continue;
    const std::string what = s.name == name ? "'" + s.name + "'"
                                            : "'" + std::string(name) + "' holds '" + s.name + "', which";
    throw InputError(what + " is an output point only (the plant records it; no block reads it through the signal router): as " +
                     std::string(role) + " it would change nothing");
  }
  return ids;
}

SignalInjection SignalInjection::None(const SignalRegistry& registry) {
  SignalInjection inj;
  inj.opened.assign(registry.size(), 0);
  inj.opened_value = Eigen::VectorXd::Zero(registry.size());
  inj.delta = Eigen::VectorXd::Zero(registry.size());
  return inj;
}

void SignalValues::Reset(const SignalRegistry& registry, const SignalInjection* injection) {
  computed_.setZero(registry.size());
  used_.setZero(registry.size());
  injection_ = (injection && !injection->empty()) ? injection : nullptr;
}

double SignalValues::Route(int id, double computed) {
  computed_[id] = computed;
  double used = computed;
  if (injection_) {
    if (injection_->opened[id]) used = injection_->opened_value[id];
    used += injection_->delta[id];
  }
  used_[id] = used;
  return used;
}

}  // namespace lvlin
