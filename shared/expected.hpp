// Expected<T, E>: a value or an error, for calls that may fail without exceptions (iceoryx style).
// C++20 and g++ 12 have no std::expected and Debian 12 packages no tl::expected, hence this small
// one; it follows std::expected's names (has_value, value, error, operator*) so it can be swapped.
#pragma once

#include <cassert>
#include <type_traits>
#include <utility>
#include <variant>

namespace reflex {

template <class E>
struct Unexpected {
  E error;
};

template <class E>
Unexpected<std::decay_t<E>> unexpected(E&& e) {
  return Unexpected<std::decay_t<E>>{std::forward<E>(e)};
}

template <class T, class E>
class [[nodiscard]] Expected {
 public:
  // By reference, not by value: over-aligned T (e.g. SpscRing's cache-line-aligned handle) would
  // otherwise trigger g++'s -Wpsabi note on every call.
  Expected(const T& v) : v_(std::in_place_index<0>, v) {}        // NOLINT: implicit like std::expected
  Expected(T&& v) : v_(std::in_place_index<0>, std::move(v)) {}  // NOLINT
  template <class G>
  Expected(Unexpected<G> u) : v_(std::in_place_index<1>, std::move(u.error)) {}  // NOLINT

  bool has_value() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return has_value(); }

  T& value() & { assert(has_value()); return std::get<0>(v_); }
  const T& value() const& { assert(has_value()); return std::get<0>(v_); }
  T&& value() && { assert(has_value()); return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  E& error() & { assert(!has_value()); return std::get<1>(v_); }
  const E& error() const& { assert(!has_value()); return std::get<1>(v_); }

 private:
  std::variant<T, E> v_;
};

template <class E>
class [[nodiscard]] Expected<void, E> {
 public:
  Expected() = default;
  template <class G>
  Expected(Unexpected<G> u) : e_(std::move(u.error)), ok_(false) {}  // NOLINT

  bool has_value() const noexcept { return ok_; }
  explicit operator bool() const noexcept { return ok_; }
  const E& error() const& { assert(!ok_); return e_; }

 private:
  E e_{};
  bool ok_ = true;
};

}  // namespace reflex
