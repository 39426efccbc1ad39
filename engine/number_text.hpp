#pragma once
// A number in a message: the shortest text that reads back (strtod) to the same double, as
// std::to_chars without a format gives it. Every message that prints a user's double (or a
// value compared with one) uses it, so two different values never print alike (std::to_string
// and "%g" print 10.0000001 and 10 as "10.000000" and "10"), and 1e308 prints as "1e+308", not
// as its 309 digits.
#include <charconv>
#include <string>

namespace efgsim {

inline std::string roundTrip(double x) {
  char buf[32];  // the longest shortest form, "-2.2250738585072014e-308", has 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

}  // namespace efgsim
