//! Integration tests of idcfd live in `tests/it/`: one test binary, modules by subject.
