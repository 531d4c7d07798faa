#include "models/gnc_channel.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lib/format_number.h"

namespace lvlin {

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
    for (const Table1D& n : s.numbers)
      if (n.size() > 1) knots_.insert(knots_.end(), n.x().begin(), n.x().end());
  }
  std::sort(knots_.begin(), knots_.end());
  knots_.erase(std::unique(knots_.begin(), knots_.end()), knots_.end());
}

TransferFunction GncChannel::At(double t) const {
  // The same products, in the same order, as the unscheduled channel always
  // had: the controller, then each filter cascaded onto it.
  TransferFunction tf = stages_.front().At(t);
  for (size_t i = 1; i < stages_.size(); ++i) tf = Cascade(tf, stages_[i].At(t));
  return tf;
}

int GncChannel::CheckedOrder(const InputLocation& where) const {
  auto order_at = [&](double t) {
    try {
      return Realize(At(t), where).order();
    } catch (const InputError& e) {
      if (!scheduled()) throw;
      throw InputError(where, "at the scheduled knot t = " + FormatNumber(t) + " s: " + e.problem());
    }
  };
  if (!scheduled()) return order_at(0.0);
  const int order = order_at(knots_.front());
  for (double t : knots_)
    if (const int n = order_at(t); n != order)
      throw InputError(where, "the schedule changes the controller's order from " + std::to_string(order) +
                                  " at t = " + FormatNumber(knots_.front()) + " s to " + std::to_string(n) +
                                  " at t = " + FormatNumber(t) +
                                  " s; a schedule may change the numbers of a channel, not its structure");
  return order;
}

}  // namespace lvlin
