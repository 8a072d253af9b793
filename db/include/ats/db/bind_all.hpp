// bind_all.hpp — bind a statement's parameters in the order they stand.
//
//   bind_all(st, run_id, name, value);   // is st.bind(1, run_id); st.bind(2, name); st.bind(3, value);
//
// For statements whose parameters ?1..?N are the values in order, so no index is
// written by hand (and none can be skipped or doubled). Each value goes through the
// Statement::bind overload of its type (integers, doubles, text, optional = NULL when
// empty); like bind, it cannot fail: a wrong index shows in the statement's step.
#pragma once

#include "ats/db/statement.hpp"

namespace ats::db {

template <class... Values>
void bind_all(Statement& st, const Values&... values) {
  int index = 0;
  (st.bind(++index, values), ...);
}

}  // namespace ats::db
