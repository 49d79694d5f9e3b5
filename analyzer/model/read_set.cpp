#include "analyzer/model/read_set.hpp"

#include <algorithm>

namespace rewardc::analyzer {

namespace {

class ReadCollector {
 public:
  explicit ReadCollector(const Model& model)
      : model_(model), seen_(2 * model.nodes.size(), false) {}

  void visit(ExprId id, bool before) {
    // A let is one subtree that every use refers to: each node is walked once a side.
    const std::size_t key = 2 * static_cast<std::size_t>(id) + (before ? 1 : 0);
    if (seen_[key]) {
      return;
    }
    seen_[key] = true;
    const Node& n = model_.node(id);
    std::vector<SlotId>& slots = before ? reads_.before : reads_.now;
    switch (n.op) {
      case Op::slot:
        slots.push_back(n.index);
        return;
      case Op::indexed_slot: {
        // The element read depends on the index's value: any of the sensor's slots.
        const Sensor& sensor = model_.sensors[static_cast<std::size_t>(n.index)];
        for (std::int32_t s = 0; s < sensor.slot_count; ++s) {
          slots.push_back(sensor.first_slot + s);
        }
        break;
      }
      case Op::action:
        reads_.action = true;
        return;
      case Op::previous:
        // The resolver refuses prev inside prev: below, everything is read before.
        visit(n.operands[0], true);
        return;
      default:
        break;
    }
    for (const ExprId operand : n.operands) {
      visit(operand, before);
    }
  }

  ReadSet done() {
    for (std::vector<SlotId>* slots : {&reads_.now, &reads_.before}) {
      std::sort(slots->begin(), slots->end());
      slots->erase(std::unique(slots->begin(), slots->end()), slots->end());
    }
    return std::move(reads_);
  }

 private:
  const Model& model_;
  std::vector<bool> seen_;
  ReadSet reads_;
};

}  // namespace

ReadSet read_set(const Model& model, ExprId expr) {
  ReadCollector collector(model);
  if (expr != no_expr) {
    collector.visit(expr, false);
  }
  return collector.done();
}

}  // namespace rewardc::analyzer
