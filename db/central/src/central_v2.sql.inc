// central_v2.sql.inc — central migration 2: traceability, the station schema v6 tables
// (docs/central-store.md "Instruments and firmware loads"): which instruments measured
// each run, and every load of a blob into a unit by the firmware loader.
R"SQL(
-- A run's instruments, carried with the run (same transaction, like its events).
CREATE TABLE run_instruments (
  id              bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  run_id          bigint NOT NULL REFERENCES runs(id),
  role            text NOT NULL CHECK (role IN ('chamber', 'scanner', 'positioner')),
  endpoint        text NOT NULL,
  identity        text NOT NULL,
  serial          text,
  asset           text,
  asset_serial    text,
  calibration_due text CHECK (calibration_due ~ '^\d{4}-\d{2}-\d{2}$'),  -- YYYY-MM-DD (::date to compare)
  provides        text,                      -- the station's exact JSON text (cast ::jsonb to query)
  matched_by      text NOT NULL CHECK (matched_by IN ('serial', 'role', 'none')),
  calibration     text NOT NULL CHECK (calibration IN ('ok', 'expired', 'unknown')),
  expired_allowed bigint NOT NULL CHECK (expired_allowed IN (0, 1)),
  time_s          double precision NOT NULL,
  recorded_at     timestamptz NOT NULL
);
CREATE INDEX ix_run_instruments_run ON run_instruments(run_id, id);
CREATE INDEX ix_run_instruments_asset ON run_instruments(asset) WHERE asset IS NOT NULL;
CREATE TRIGGER run_instruments_own_station AFTER INSERT ON run_instruments REFERENCING NEW TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();

-- Loads of coefficient blobs into units; a load is its guid (a second sync adds nothing).
-- station_id: the station login that synced it (NULL when another login did).
CREATE TABLE firmware_loads (
  id            bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  guid          uuid NOT NULL UNIQUE,
  station_id    bigint REFERENCES stations(id) DEFAULT ats_login_station(),
  device_serial text NOT NULL,
  crc32         bigint NOT NULL CHECK (crc32 BETWEEN 0 AND 4294967295),
  result        text NOT NULL CHECK (result IN ('loaded', 'refused', 'failed')),
  detail        text NOT NULL,
  port          text NOT NULL,
  blob_path     text NOT NULL,
  loaded_by     text NOT NULL,
  loaded_at     timestamptz NOT NULL
);
CREATE INDEX ix_firmware_loads_serial ON firmware_loads(device_serial, loaded_at);

GRANT SELECT ON run_instruments, firmware_loads TO ats_station, ats_engineer, ats_exporter;
GRANT INSERT ON run_instruments, firmware_loads TO ats_station;
)SQL"
