#pragma once
// Keyset pagination over a result that holds one row more than a page.

#include <algorithm>
#include <string>
#include <utility>

#include "storage/model_store.h"
#include "storage/postgres/connection.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {

// Up to `size` items read from `rows` (LIMITed to size + 1) with
// `read_row(rows, row)` -> StatusOr<T>. If a further row exists, the page's
// next_page_token is `token_for(rows, row)` of the last item read.
template <typename T, typename ReadRow, typename TokenFor>
StatusOr<Page<T>> ReadPage(const Result& rows, int size, ReadRow read_row, TokenFor token_for) {
  Page<T> page;
  const int count = std::min(rows.rows(), size);
  for (int row = 0; row < count; ++row) {
    SIGHTLINE_ASSIGN_OR_RETURN(T item, read_row(rows, row));
    page.items.push_back(std::move(item));
  }
  if (rows.rows() > size && size > 0) page.next_page_token = token_for(rows, size - 1);
  return page;
}

}  // namespace sightline::storage::postgres
