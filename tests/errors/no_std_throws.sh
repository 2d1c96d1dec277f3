#!/bin/bash
# The libraries throw herd errors only (herd/core/error.h): no `throw std::...` in their sources, save std::bad_alloc
# (out of memory, exit 3, caught as such) and rethrows of a captured std::exception_ptr.
root=$1
found=$(cd "$root" && grep -rnE 'throw std::[a-z_]+' --include='*.cc' --include='*.h' \
  core control maps planning mission render apps python/src | grep -v 'throw std::bad_alloc()')
if [ -n "$found" ]; then
  echo "throws of std:: exceptions (throw an InputError, EnvironmentError or HERD_DEMAND instead):"
  echo "$found"
  exit 1
fi
echo "no throw std:: in the libraries"
