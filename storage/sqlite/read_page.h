#pragma once
// Keyset pagination over a query that selects one row more than a page.

#include <string>
#include <utility>

#include "storage/model_store.h"
#include "storage/sqlite/statement.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {

// Reads up to `size` items from `query` (which must be LIMITed to size + 1)
// with `read_row(query)` -> StatusOr<T>. If a further row exists, the page's
// next_page_token is `token_for(query)` taken at the last item read, so the
// last page carries no token.
template <typename T, typename ReadRow, typename TokenFor>
StatusOr<Page<T>> ReadPage(Statement& query, int size, ReadRow read_row, TokenFor token_for) {
  Page<T> page;
  std::string last_token;
  while (true) {
    SIGHTLINE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    if (static_cast<int>(page.items.size()) == size) {
      page.next_page_token = std::move(last_token);
      break;
    }
    SIGHTLINE_ASSIGN_OR_RETURN(T item, read_row(query));
    page.items.push_back(std::move(item));
    last_token = token_for(query);
  }
  return page;
}

}  // namespace sightline::storage::sqlite
