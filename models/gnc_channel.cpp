#include "models/gnc_channel.h"

#include <algorithm>
#include <utility>
#include <stdexcept>
#include <string>

#include "lib/format_number.h"

namespace lvlin {

namespace {

std::vector<double> SortedUnique(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// Calls f(t) at every knot (once, at t = 0, without knots). An InputError
// from a knot is reported at `where` and names the knot; without knots one
// with a location of its own is passed on as it is.
template <class F>
void AtEveryKnot(const std::vector<double>& knots, const InputLocation& where, F&& f) {
  const bool scheduled = !knots.empty();
  for (double t : scheduled ? knots : std::vector<double>{0.0}) {
    try {
      f(t);
    } catch (const InputError& e) {
      if (!scheduled && !e.where().file.empty()) throw;
      throw InputError(where, (scheduled ? "at the scheduled knot t = " + FormatNumber(t) + " s: " : std::string()) +
                                  e.problem());
    }
  }
}

}  // namespace

int GncStage::NumberCount(Kind kind) {
  switch (kind) {
    case Kind::kGain: return 1;
    case Kind::kPd: return 3;
    case Kind::kPid: return 4;
    case Kind::kTransferFunction: return 0;
    case Kind::kNotch: return 3;
    case Kind::kLowPass2: return 2;
    case Kind::kLag: return 1;
    case Kind::kSecondOrder: return 4;
  }
  return 0;
}

TransferFunction GncStage::At(double t) const {
  std::vector<double> p(numbers.size());
  for (size_t i = 0; i < numbers.size(); ++i) p[i] = numbers[i](t);
  switch (kind) {
    case Kind::kGain: return Gain(p[0]);
    case Kind::kPd: return Pd(p[0], p[1], p[2]);
    case Kind::kPid: return Pid(p[0], p[1], p[2], p[3]);
    case Kind::kTransferFunction: return fixed;
    case Kind::kNotch: return Notch(p[0], p[1], p[2]);
    case Kind::kLowPass2: return LowPass2(p[0], p[1]);
    case Kind::kLag: return FirstOrderLag(p[0]);
    case Kind::kSecondOrder: return SecondOrderFilter(p[0], p[1], p[2], p[3]);
  }
  return fixed;
}

std::vector<double> GncStage::knots() const {
  std::vector<double> k;
  for (const Table1D& n : numbers)
    if (n.size() > 1) k.insert(k.end(), n.x().begin(), n.x().end());
  return SortedUnique(std::move(k));
}

void GncStage::CheckAtKnots(const InputLocation& where) const {
  AtEveryKnot(knots(), where, [&](double t) { At(t); });
}

GncChannel::GncChannel(TransferFunction tf) {
  GncStage stage;
  stage.fixed = std::move(tf);
  stages_.push_back(std::move(stage));
}

GncChannel::GncChannel(std::vector<GncStage> stages) : stages_(std::move(stages)) {
  if (stages_.empty()) throw std::invalid_argument("GncChannel: no stages");
  for (const GncStage& s : stages_) {
    if (static_cast<int>(s.numbers.size()) != GncStage::NumberCount(s.kind))
      throw std::invalid_argument("GncChannel: a stage has " + std::to_string(s.numbers.size()) +
                                  " numbers, its kind takes " + std::to_string(GncStage::NumberCount(s.kind)));
    const std::vector<double> k = s.knots();
    knots_.insert(knots_.end(), k.begin(), k.end());
  }
  knots_ = SortedUnique(std::move(knots_));
}

TransferFunction GncChannel::At(double t) const {
  // The same products, in the same order, as the unscheduled channel always
  // had: the controller, then each filter cascaded onto it.
  TransferFunction tf = stages_.front().At(t);
  for (size_t i = 1; i < stages_.size(); ++i) tf = Cascade(tf, stages_[i].At(t));
  return tf;
}

int GncChannel::CheckedOrder(const InputLocation& where) const {
  std::vector<std::pair<double, int>> orders;  // (knot, order)
  AtEveryKnot(knots_, where, [&](double t) { orders.emplace_back(t, Realize(At(t), where).order()); });
  for (const auto& [t, n] : orders)
    if (n != orders.front().second)
      throw InputError(where, "the schedule changes the controller's order from " +
                                  std::to_string(orders.front().second) + " at t = " +
                                  FormatNumber(orders.front().first) + " s to " + std::to_string(n) + " at t = " +
                                  FormatNumber(t) +
                                  " s; a schedule may change the numbers of a channel, not its structure");
  return orders.front().second;
}

}  // namespace lvlin
