//! Integration tests of the lab, one module per topic.

mod training;
