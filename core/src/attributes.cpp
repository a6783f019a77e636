#include "hexdual/core/attributes.hpp"

#include <algorithm>

namespace hexdual {

Attribute* AttributeSet::find(const std::string& name) {
  auto it = std::find_if(attrs_.begin(), attrs_.end(), [&](const Attribute& a) { return a.name == name; });
  return it == attrs_.end() ? nullptr : &*it;
}

const Attribute* AttributeSet::find(const std::string& name) const {
  return const_cast<AttributeSet*>(this)->find(name);
}

void AttributeSet::insert(Attribute a) {
  if (a.components < 1) throw Error("attribute '" + a.name + "': components must be >= 1");
  if (a.size() != size_ * static_cast<std::size_t>(a.components))
    throw Error("attribute '" + a.name + "' has " + std::to_string(a.size()) + " values, expected " +
                std::to_string(size_ * static_cast<std::size_t>(a.components)));
  remove(a.name);
  attrs_.push_back(std::move(a));
}

void AttributeSet::resize(std::size_t n) {
  size_ = n;
  for (Attribute& a : attrs_)
    std::visit([&](auto& v) { v.resize(n * static_cast<std::size_t>(a.components)); }, a.values);
}

void AttributeSet::gather(std::span<const std::uint32_t> old_of_new) {
  for (Attribute& a : attrs_) {
    const auto k = static_cast<std::size_t>(a.components);
    std::visit(
        [&](auto& v) {
          std::remove_reference_t<decltype(v)> out(old_of_new.size() * k);
          for (std::size_t i = 0; i < old_of_new.size(); ++i)
            for (std::size_t j = 0; j < k; ++j) out[i * k + j] = v[old_of_new[i] * k + j];
          v = std::move(out);
        },
        a.values);
  }
  size_ = old_of_new.size();
}

}  // namespace hexdual
