/* libreflex_rtdb.so is reflex_rtdb's objects linked whole; this file only gives the target a source. */
typedef int reflex_rtdb_c_translation_unit_is_not_empty;
