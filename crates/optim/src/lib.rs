//! tether-optim
