// The one error type host boundaries throw for bad input (files, CLI, jobs).
//
// The message names where (file, line, column or field) and what was expected,
// e.g. "prosthesis.csv:42: column 'ankle_angle_deg': 'abc' is not a number".
// app/ catches it, prints what(), exits 1. controllers/ never throws.
#pragma once

#include <stdexcept>
#include <string>

namespace ankletune::datasets {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace ankletune::datasets
