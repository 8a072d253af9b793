// schema_v6.sql.inc — migration 6: traceability — which instruments measured a run (their
// identity as reported, endpoint, the station file's asset and calibration data) and every
// load of a coefficient blob into a unit by the firmware loader (docs/schema.md
// "Instruments and firmware loads (v6)").
R"SQL(
-- One row per instrument of a run when the run starts (and again when a reconnect finds
-- a different identity at the same endpoint): what the instrument said it is.
CREATE TABLE run_instruments (
  id              INTEGER PRIMARY KEY,
  run_id          INTEGER NOT NULL REFERENCES runs(id),
  role            TEXT NOT NULL CHECK (role IN ('chamber', 'scanner', 'positioner')),
  endpoint        TEXT NOT NULL,
  -- As reported: the *IDN? answer ("maker,model,serial,firmware"), the chamber
  -- controller's identity; '' when the protocol has no identity query.
  identity        TEXT NOT NULL,
  -- The serial field of *IDN? (its third field); NULL when the identity has none.
  serial          TEXT,
  -- From the station file (station.toml), NULL when no instrument of it matched:
  asset           TEXT,           -- asset number
  asset_serial    TEXT,           -- the serial the station file gives
  calibration_due TEXT,           -- YYYY-MM-DD: the last day the calibration is valid
  provides        TEXT,           -- JSON array of the channels / sensors it provides
  -- How the station file's instrument was found: by the reported serial, by role only
  -- (the serials differ or the instrument reports none), or not at all.
  matched_by      TEXT NOT NULL DEFAULT 'none' CHECK (matched_by IN ('serial', 'role', 'none')),
  -- ok / expired on the run's start date; unknown without a due date.
  calibration     TEXT NOT NULL DEFAULT 'unknown' CHECK (calibration IN ('ok', 'expired', 'unknown')),
  -- 1 when the run went on past an expired calibration (--allow-expired-calibration).
  expired_allowed INTEGER NOT NULL DEFAULT 0 CHECK (expired_allowed IN (0, 1)),
  time_s          REAL NOT NULL,  -- run time when recorded, s (0 at the start)
  recorded_at     TEXT NOT NULL
);
CREATE INDEX ix_run_instruments_run ON run_instruments(run_id, id);

-- One row per load attempt of reports/loader/ats_load.py --db FILE.
CREATE TABLE firmware_loads (
  id            INTEGER PRIMARY KEY,
  guid          TEXT NOT NULL UNIQUE,  -- the load's own id (the central store keeps it once)
  device_serial TEXT NOT NULL,         -- --serial, the unit loaded
  crc32         INTEGER NOT NULL,      -- the blob's CRC-32 (its last four bytes)
  result        TEXT NOT NULL CHECK (result IN ('loaded', 'refused', 'failed')),
  detail        TEXT NOT NULL DEFAULT '',  -- the loader's message when not loaded
  port          TEXT NOT NULL,
  blob_path     TEXT NOT NULL,
  loaded_by     TEXT NOT NULL,
  loaded_at     TEXT NOT NULL
);
CREATE INDEX ix_firmware_loads_serial ON firmware_loads(device_serial, loaded_at);
)SQL"
