// schema_v1.sql.inc — migration 1: the first ATS schema (see docs/schema.md).
// Included by migrations.cpp as a raw string. Units are in column names.
R"SQL(
CREATE TABLE schema_migrations (
  version     INTEGER PRIMARY KEY,
  description TEXT NOT NULL,
  applied_at  TEXT NOT NULL,            -- UTC ISO-8601
  software_version TEXT NOT NULL
);

CREATE TABLE stations (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL UNIQUE,
  location   TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL
);

CREATE TABLE lots (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL UNIQUE,
  created_at TEXT NOT NULL
);

CREATE TABLE devices (
  id         INTEGER PRIMARY KEY,
  serial     TEXT NOT NULL UNIQUE,
  model      TEXT NOT NULL DEFAULT '',
  lot_id     INTEGER REFERENCES lots(id),
  created_at TEXT NOT NULL
);
CREATE INDEX ix_devices_lot ON devices(lot_id);

CREATE TABLE runs (
  id               INTEGER PRIMARY KEY,
  guid             TEXT NOT NULL UNIQUE,
  station_id       INTEGER REFERENCES stations(id),
  operator         TEXT NOT NULL DEFAULT '',
  plan_path        TEXT NOT NULL DEFAULT '',
  plan_toml        TEXT NOT NULL DEFAULT '',
  status           TEXT NOT NULL DEFAULT 'running'
                   CHECK (status IN ('running', 'completed', 'aborted', 'interrupted')),
  software_version TEXT NOT NULL DEFAULT '',
  started_at       TEXT NOT NULL,        -- UTC ISO-8601
  ended_at         TEXT,                 -- UTC ISO-8601, NULL while running
  notes            TEXT NOT NULL DEFAULT ''
);
CREATE INDEX ix_runs_station ON runs(station_id, started_at);
CREATE INDEX ix_runs_started ON runs(started_at);

CREATE TABLE run_devices (
  run_id    INTEGER NOT NULL REFERENCES runs(id),
  device_id INTEGER NOT NULL REFERENCES devices(id),
  slot      INTEGER,                     -- fixture position, NULL if unknown
  channel   INTEGER,                     -- scanner channel, e.g. 101, NULL if unknown
  load_ohm  REAL,                        -- precision load resistor, ohm
  PRIMARY KEY (run_id, device_id)
) WITHOUT ROWID;
CREATE INDEX ix_run_devices_device ON run_devices(device_id, run_id);

-- One row per device reading. seq is per run, strictly increasing in the order
-- the readings were taken, across all devices of the run. No declared foreign
-- keys (SampleWriter checks run and device once per pair; a foreign-key probe
-- per row cost 12-18 % of ingestion rate, measured). Per-device access goes through
-- run_devices (device -> runs) and the (run_id, seq) range of each run.
CREATE TABLE samples (
  run_id         INTEGER NOT NULL,
  seq            INTEGER NOT NULL,
  device_id      INTEGER NOT NULL,
  time_s         REAL    NOT NULL,       -- since run start, s
  cycle          INTEGER NOT NULL DEFAULT 0,
  segment        INTEGER NOT NULL DEFAULT 0,
  setpoint_c     REAL,                   -- chamber setpoint, degC
  air_temp_c     REAL,                   -- chamber air, degC
  fixture_temp_c REAL,                   -- fixture / case, degC
  dut_temp_c     REAL,                   -- device internal sensor, degC, NULL if not read
  position_deg   REAL,                   -- positioner angle, deg
  raw_value      REAL    NOT NULL,       -- reading in raw_unit
  raw_unit       TEXT    NOT NULL,       -- e.g. 'V', 'mA'
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;

CREATE TABLE chamber_log (
  run_id         INTEGER NOT NULL,
  time_s         REAL    NOT NULL,       -- since run start, s
  setpoint_c     REAL,                   -- degC
  air_temp_c     REAL,                   -- degC
  product_temp_c REAL,                   -- fixture / product probe, degC
  PRIMARY KEY (run_id, time_s)
) WITHOUT ROWID;

CREATE TABLE events (
  id          INTEGER PRIMARY KEY,
  run_id      INTEGER NOT NULL REFERENCES runs(id),
  time_s      REAL    NOT NULL,          -- since run start, s
  kind        TEXT    NOT NULL
              CHECK (kind IN ('state', 'fault', 'operator', 'training', 'info', 'warning')),
  message     TEXT    NOT NULL,
  detail_json TEXT,                      -- optional JSON object
  created_at  TEXT    NOT NULL           -- UTC ISO-8601
);
CREATE INDEX ix_events_run ON events(run_id, time_s);

CREATE TABLE fits (
  id               INTEGER PRIMARY KEY,
  model            TEXT NOT NULL,        -- e.g. 'poly3_bias_sf'
  software_version TEXT NOT NULL,
  created_at       TEXT NOT NULL,        -- UTC ISO-8601
  result_json      TEXT NOT NULL CHECK (json_valid(result_json))
);

CREATE TABLE fit_runs (
  fit_id INTEGER NOT NULL REFERENCES fits(id),
  run_id INTEGER NOT NULL REFERENCES runs(id),
  PRIMARY KEY (fit_id, run_id)
) WITHOUT ROWID;
CREATE INDEX ix_fit_runs_run ON fit_runs(run_id);

CREATE TABLE coefficient_sets (
  id          INTEGER PRIMARY KEY,
  fit_id      INTEGER NOT NULL REFERENCES fits(id),
  device_id   INTEGER NOT NULL REFERENCES devices(id),
  format      TEXT    NOT NULL,          -- blob layout name, e.g. 'ats-coef-v1'
  blob        BLOB    NOT NULL,
  exported_by TEXT    NOT NULL DEFAULT '',
  exported_at TEXT    NOT NULL           -- UTC ISO-8601
);
CREATE INDEX ix_coefficient_sets_device ON coefficient_sets(device_id, exported_at);
CREATE INDEX ix_coefficient_sets_fit ON coefficient_sets(fit_id);

CREATE TABLE run_parameters (
  run_id    INTEGER NOT NULL REFERENCES runs(id),
  device_id INTEGER NOT NULL REFERENCES devices(id),
  name      TEXT    NOT NULL,            -- e.g. 'bias_tref_g', 'sf_tref'
  value     REAL    NOT NULL,
  sigma     REAL,                        -- 1-sigma, same unit as value
  unit      TEXT    NOT NULL DEFAULT '', -- e.g. 'g', 'mA/g', 'ppm/degC'
  fit_id    INTEGER REFERENCES fits(id),
  PRIMARY KEY (run_id, device_id, name)
) WITHOUT ROWID;
CREATE INDEX ix_run_parameters_device ON run_parameters(device_id, name);

-- Views for quality engineers ------------------------------------------------

CREATE VIEW v_run_summary AS
SELECT r.id AS run_id, r.guid, st.name AS station, r.operator, r.status,
       r.started_at, r.ended_at,
       CASE WHEN r.ended_at IS NULL THEN NULL
            ELSE round((julianday(r.ended_at) - julianday(r.started_at)) * 86400.0, 3) END
         AS duration_s,
       (SELECT count(*) FROM run_devices rd WHERE rd.run_id = r.id) AS device_count,
       (SELECT count(*) FROM samples s WHERE s.run_id = r.id) AS sample_count,
       (SELECT max(s.time_s) FROM samples s WHERE s.run_id = r.id) AS last_sample_time_s,
       (SELECT count(*) FROM events e WHERE e.run_id = r.id) AS event_count,
       (SELECT count(*) FROM events e WHERE e.run_id = r.id AND e.kind = 'fault') AS fault_count,
       r.software_version, r.plan_path
FROM runs r LEFT JOIN stations st ON st.id = r.station_id;

CREATE VIEW v_device_runs AS
SELECT d.serial, d.model, l.name AS lot, r.id AS run_id, r.guid, st.name AS station,
       r.status, r.started_at, r.ended_at, rd.slot, rd.channel,
       ROW_NUMBER() OVER (PARTITION BY d.id ORDER BY r.started_at, r.id) AS run_index
FROM run_devices rd
JOIN devices d ON d.id = rd.device_id
JOIN runs r ON r.id = rd.run_id
LEFT JOIN lots l ON l.id = d.lot_id
LEFT JOIN stations st ON st.id = r.station_id;

CREATE VIEW v_device_trend AS
SELECT d.serial, d.model, l.name AS lot, st.name AS station, r.id AS run_id, r.guid,
       r.started_at, r.status, p.name AS parameter, p.value, p.sigma, p.unit, p.fit_id,
       ROW_NUMBER() OVER (PARTITION BY p.device_id, p.name ORDER BY r.started_at, r.id) AS run_index
FROM run_parameters p
JOIN devices d ON d.id = p.device_id
JOIN runs r ON r.id = p.run_id
LEFT JOIN lots l ON l.id = d.lot_id
LEFT JOIN stations st ON st.id = r.station_id;

-- Standard deviations use the two-pass form sum((x - mean)^2) / (n - 1): the
-- one-pass sum-of-squares form cancels catastrophically for a scale factor of
-- 1.3 mA/g with a ppm-level spread.
CREATE VIEW v_device_parameter_stats AS
WITH m AS (SELECT device_id, name, avg(value) AS mean FROM run_parameters GROUP BY device_id, name)
SELECT d.serial, l.name AS lot, p.name AS parameter, min(p.unit) AS unit,
       count(*) AS run_count, m.mean AS mean,
       CASE WHEN count(*) > 1
            THEN sqrt(sum((p.value - m.mean) * (p.value - m.mean)) / (count(*) - 1)) END AS stddev,
       min(p.value) AS min_value, max(p.value) AS max_value
FROM run_parameters p
JOIN m ON m.device_id = p.device_id AND m.name = p.name
JOIN devices d ON d.id = p.device_id
LEFT JOIN lots l ON l.id = d.lot_id
GROUP BY p.device_id, p.name;

CREATE VIEW v_lot_parameter_stats AS
WITH m AS (SELECT d.lot_id, p.name, avg(p.value) AS mean
           FROM run_parameters p JOIN devices d ON d.id = p.device_id
           WHERE d.lot_id IS NOT NULL GROUP BY d.lot_id, p.name)
SELECT l.name AS lot, p.name AS parameter, min(p.unit) AS unit,
       count(DISTINCT p.device_id) AS device_count, count(*) AS value_count,
       m.mean AS mean,
       CASE WHEN count(*) > 1
            THEN sqrt(sum((p.value - m.mean) * (p.value - m.mean)) / (count(*) - 1)) END AS stddev
FROM run_parameters p
JOIN devices d ON d.id = p.device_id
JOIN lots l ON l.id = d.lot_id
JOIN m ON m.lot_id = d.lot_id AND m.name = p.name
GROUP BY l.id, p.name;

CREATE VIEW v_run_device_samples AS
SELECT s.run_id, d.serial, count(*) AS sample_count,
       min(s.time_s) AS first_time_s, max(s.time_s) AS last_time_s,
       min(coalesce(s.dut_temp_c, s.fixture_temp_c)) AS min_temp_c,
       max(coalesce(s.dut_temp_c, s.fixture_temp_c)) AS max_temp_c,
       avg(s.raw_value) AS mean_raw_value, min(s.raw_unit) AS raw_unit
FROM samples s JOIN devices d ON d.id = s.device_id
GROUP BY s.run_id, s.device_id;

CREATE VIEW v_events AS
SELECT e.id AS event_id, r.guid, st.name AS station, e.run_id, e.time_s, e.kind,
       e.message, e.detail_json, e.created_at
FROM events e JOIN runs r ON r.id = e.run_id
LEFT JOIN stations st ON st.id = r.station_id;

CREATE VIEW v_coefficient_sets AS
SELECT c.id AS coefficient_set_id, d.serial, c.format, length(c.blob) AS blob_bytes,
       c.exported_by, c.exported_at, f.id AS fit_id, f.model, f.software_version,
       (SELECT group_concat(r.guid, ',') FROM fit_runs fr JOIN runs r ON r.id = fr.run_id
         WHERE fr.fit_id = f.id) AS run_guids
FROM coefficient_sets c
JOIN devices d ON d.id = c.device_id
JOIN fits f ON f.id = c.fit_id;
)SQL"
