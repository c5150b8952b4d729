// Error: what went wrong at a non-RT boundary (init, config, tools) — a code for programs and a
// message for people that names what to fix. RT-safe calls return plain enums instead.
#pragma once

#include <cerrno>
#include <cstring>
#include <string>

#include "shared/expected.hpp"

namespace reflex {

enum class Errc {
  ok = 0,
  invalid_argument,
  not_found,
  already_exists,
  version_mismatch,
  size_mismatch,
  permission_denied,
  busy,
  stale,
  io,
  parse,
  unsupported,
  timed_out,
  no_space,
};

struct Error {
  Errc code = Errc::ok;
  std::string message;
};

template <class T>
using Result = Expected<T, Error>;

/// [non-rt] An error from errno: "what: strerror(errno)".
inline Error errno_error(Errc code, const std::string& what, int err = errno) {
  return Error{code, what + ": " + std::strerror(err)};
}

inline Unexpected<Error> fail(Errc code, std::string message) {
  return Unexpected<Error>{Error{code, std::move(message)}};
}

}  // namespace reflex
