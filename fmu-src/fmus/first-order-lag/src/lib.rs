//! The FirstOrderLag example FMU (the book's "Adding an FMU").
fmi_glue::export!(diffdrive_fmu::first_order_lag::FirstOrderLag);
