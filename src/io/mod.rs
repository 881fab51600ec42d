//! Reading drawings made in other tools.
