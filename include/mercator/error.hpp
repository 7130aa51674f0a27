//! \file error.hpp
//! Exception types of the library (DESIGN.md "Library style").
#pragma once

#include <stdexcept>
#include <string>

namespace mercator {

//! Base of every exception the library throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! Bad or unsupported input: malformed file content, NaN coordinates, bad indices, bad options.
class InputError : public Error {
 public:
  using Error::Error;
};

//! The mesh has the wrong topology for a method (not a disc, wrong genus, ...).
class TopologyError : public Error {
 public:
  using Error::Error;
};

//! A file could not be opened, read or written.
class IOError : public Error {
 public:
  using Error::Error;
};

//! A numerical solver failed (factorization broke down, matrix singular).
class SolverError : public Error {
 public:
  using Error::Error;
};

}  // namespace mercator
