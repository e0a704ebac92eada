//! The robot and its controller, from the paper; knows nothing of FMI.
pub mod closed_loop;
pub mod controller;
pub mod dynamics;
pub mod path;
