// The errors trunkfes throws: one hierarchy under trunkfes::Error, whose what() names the file,
// element, argument or posture and what was expected. A front-end catches Error; it can tell the
// caller's mistakes (InputError and FileError) from outputs it could not write (OutputError) and
// from a result that failed its own check (SolverError, never returned as a result).
#pragma once
#include <stdexcept>
#include <string>

namespace trunkfes {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Input the caller must fix: an argument out of range or not finite, a vector of the wrong size,
// a workspace made for another model, an unknown name, a model or setup that cannot do what is asked.
class InputError : public Error {
 public:
  using Error::Error;
};

// A file that is malformed or unsupported, or cannot be read: "file:line: element: problem".
class FileError : public InputError {
 public:
  using InputError::InputError;
};

// An output that could not be written (folder not creatable or writable, disk full, rename failed).
class OutputError : public Error {
 public:
  using Error::Error;
};

// A solver's answer that failed the invariant checked on every solve (the equalities, the bounds).
class SolverError : public Error {
 public:
  using Error::Error;
};

}  // namespace trunkfes
