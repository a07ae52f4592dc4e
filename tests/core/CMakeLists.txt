# Core tests are added here (one binary per folder of core/).
