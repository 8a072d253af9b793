// central_v1.sql.inc — central migration 1: the factory's PostgreSQL store (see
// docs/central-store.md). Included by migrations.cpp as a raw string; run in one
// transaction by the store's owner. The tables follow the station's SQLite schema v3
// column for column (units in the names), with central ids of their own: a station's
// rows are found again by run GUID, station name, lot name, device serial, and the
// natural keys of fits and exports.
R"SQL(
-- Roles (cluster-wide, created once): stations write, engineers read, exporters read
-- and record exports. Login roles are members of one of them (ats central grant).
DO $roles$
BEGIN
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'ats_station') THEN CREATE ROLE ats_station NOLOGIN; END IF;
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'ats_engineer') THEN CREATE ROLE ats_engineer NOLOGIN; END IF;
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'ats_exporter') THEN CREATE ROLE ats_exporter NOLOGIN; END IF;
END
$roles$;

-- Timestamps are timestamptz; ats_iso() gives them back as the stations write them:
-- UTC ISO-8601 with milliseconds, "2026-12-13T18:20:00.123Z".
CREATE FUNCTION ats_iso(t timestamptz) RETURNS text LANGUAGE sql IMMUTABLE PARALLEL SAFE
  RETURN to_char(t AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS.MS"Z"');

CREATE TABLE stations (
  id         bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name       text NOT NULL UNIQUE,
  location   text NOT NULL DEFAULT '',
  created_at timestamptz NOT NULL DEFAULT now()   -- when the central store first saw it
);

-- Which login writes for which station (ats central grant LOGIN --station NAME).
CREATE TABLE station_logins (
  login      name PRIMARY KEY,
  station_id bigint NOT NULL REFERENCES stations(id),
  granted_at timestamptz NOT NULL DEFAULT now()
);

CREATE TABLE lots (
  id         bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name       text NOT NULL UNIQUE,
  created_at timestamptz NOT NULL DEFAULT now()
);

CREATE TABLE devices (
  id         bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  serial     text NOT NULL UNIQUE,
  model      text NOT NULL DEFAULT '',
  lot_id     bigint REFERENCES lots(id),
  created_at timestamptz NOT NULL DEFAULT now()
);
CREATE INDEX ix_devices_lot ON devices(lot_id);

CREATE TABLE runs (
  id               bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  guid             uuid NOT NULL UNIQUE,
  station_id       bigint REFERENCES stations(id),
  operator         text NOT NULL DEFAULT '',
  plan_path        text NOT NULL DEFAULT '',
  plan_toml        text NOT NULL DEFAULT '',
  status           text NOT NULL CHECK (status IN ('running', 'completed', 'aborted', 'interrupted')),
  software_version text NOT NULL DEFAULT '',
  started_at       timestamptz NOT NULL,
  ended_at         timestamptz,
  notes            text NOT NULL DEFAULT '',
  source           text NOT NULL DEFAULT 'station' CHECK (source IN ('station', 'import')),
  source_file      text,
  -- What the sync carried, so the next sync recognises the same run (docs/central-store.md).
  sample_count      bigint NOT NULL DEFAULT 0,
  chamber_log_count bigint NOT NULL DEFAULT 0,
  event_count       bigint NOT NULL DEFAULT 0,
  device_count      bigint NOT NULL DEFAULT 0,
  synced_at        timestamptz NOT NULL DEFAULT now(),
  synced_by        name NOT NULL DEFAULT session_user
);
CREATE INDEX ix_runs_station ON runs(station_id, started_at);
CREATE INDEX ix_runs_started ON runs(started_at);

CREATE TABLE run_devices (
  run_id    bigint NOT NULL REFERENCES runs(id),
  device_id bigint NOT NULL REFERENCES devices(id),
  slot      bigint,
  channel   bigint,
  load_ohm  double precision,
  PRIMARY KEY (run_id, device_id)
);
CREATE INDEX ix_run_devices_device ON run_devices(device_id, run_id);

-- One row per device reading, partitioned by the month the run started (UTC):
-- run_month is the first day of that month. Partitions samples_YYYY_MM are made by
-- ats_samples_partition() when a sync first needs one. As on the station, no declared
-- foreign keys (a probe per row would cost more than the rest of the insert).
CREATE TABLE samples (
  run_id         bigint NOT NULL,
  run_month      date   NOT NULL,
  seq            bigint NOT NULL,
  device_id      bigint NOT NULL,
  time_s         double precision NOT NULL,
  cycle          integer NOT NULL DEFAULT 0,
  segment        integer NOT NULL DEFAULT 0,
  setpoint_c     double precision,
  air_temp_c     double precision,
  fixture_temp_c double precision,
  dut_temp_c     double precision,
  position_deg   double precision,
  raw_value      double precision NOT NULL,
  raw_unit       text NOT NULL,
  input_g        double precision,
  pendulous_g    double precision,
  output_axis_g  double precision,
  PRIMARY KEY (run_id, seq, run_month)
) PARTITION BY RANGE (run_month);

CREATE TABLE chamber_log (
  run_id         bigint NOT NULL REFERENCES runs(id),
  time_s         double precision NOT NULL,
  setpoint_c     double precision,
  air_temp_c     double precision,
  product_temp_c double precision,
  PRIMARY KEY (run_id, time_s)
);

CREATE TABLE events (
  id          bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  run_id      bigint NOT NULL REFERENCES runs(id),
  time_s      double precision NOT NULL,
  kind        text NOT NULL CHECK (kind IN ('state', 'fault', 'operator', 'training', 'info', 'warning')),
  message     text NOT NULL,
  detail_json text,                       -- the station's exact JSON text (cast ::jsonb to query)
  created_at  timestamptz NOT NULL
);
CREATE INDEX ix_events_run ON events(run_id, time_s);

-- A fit is found again by (device, created_at, model); result_json is the station's exact
-- text (the exported blob's fit identity hashes it).
CREATE TABLE fits (
  id               bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  device_id        bigint REFERENCES devices(id),
  model            text NOT NULL,
  software_version text NOT NULL,
  created_at       timestamptz NOT NULL,
  result_json      text NOT NULL,
  UNIQUE NULLS NOT DISTINCT (device_id, created_at, model)
);
CREATE INDEX ix_fits_device ON fits(device_id, created_at);

CREATE TABLE fit_runs (
  fit_id bigint NOT NULL REFERENCES fits(id),
  run_id bigint NOT NULL REFERENCES runs(id),
  PRIMARY KEY (fit_id, run_id)
);
CREATE INDEX ix_fit_runs_run ON fit_runs(run_id);

-- Exports: synced from stations (station_id = where it was exported) or recorded by
-- `ats export --db postgresql://…` (station_id NULL).
CREATE TABLE coefficient_sets (
  id          bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  fit_id      bigint NOT NULL REFERENCES fits(id),
  device_id   bigint NOT NULL REFERENCES devices(id),
  format      text NOT NULL,
  blob        bytea NOT NULL,
  exported_by text NOT NULL DEFAULT '',
  exported_at timestamptz NOT NULL,
  crc32       bigint,
  output_path text NOT NULL DEFAULT '',
  station_id  bigint REFERENCES stations(id),
  UNIQUE (fit_id, device_id, format, exported_at)
);
CREATE INDEX ix_coefficient_sets_device ON coefficient_sets(device_id, exported_at);
CREATE INDEX ix_coefficient_sets_fit ON coefficient_sets(fit_id);

CREATE TABLE run_parameters (
  run_id    bigint NOT NULL REFERENCES runs(id),
  device_id bigint NOT NULL REFERENCES devices(id),
  name      text NOT NULL,
  value     double precision NOT NULL,
  sigma     double precision,
  unit      text NOT NULL DEFAULT '',
  fit_id    bigint REFERENCES fits(id),
  PRIMARY KEY (run_id, device_id, name)
);
CREATE INDEX ix_run_parameters_device ON run_parameters(device_id, name);
CREATE INDEX ix_run_parameters_name_device ON run_parameters(name, device_id, run_id);

-- ---- who may write what ------------------------------------------------------------

-- The station the session's login writes for; NULL for other logins.
CREATE FUNCTION ats_login_station() RETURNS bigint LANGUAGE sql STABLE SECURITY DEFINER
  SET search_path = public, pg_temp
  RETURN (SELECT station_id FROM station_logins WHERE login = session_user);

-- True when the session's login is a station login (a direct member of ats_station).
CREATE FUNCTION ats_is_station_login() RETURNS boolean LANGUAGE sql STABLE SECURITY DEFINER
  SET search_path = public, pg_temp
  RETURN EXISTS (SELECT FROM pg_auth_members m JOIN pg_roles g ON g.oid = m.roleid
                 JOIN pg_roles u ON u.oid = m.member
                 WHERE g.rolname = 'ats_station' AND u.rolname = session_user);

-- Runs: a station login inserts runs of its own station only.
ALTER TABLE runs ENABLE ROW LEVEL SECURITY;
CREATE POLICY runs_read ON runs FOR SELECT USING (true);
CREATE POLICY runs_station_insert ON runs FOR INSERT TO ats_station
  WITH CHECK (station_id = ats_login_station());

-- Rows that belong to a run (samples, chamber log, events, devices of a run, parameters,
-- fit links): once per statement (COPY included), every new row's run must be the
-- login's station's. Row-level security cannot guard these: COPY FROM refuses tables
-- with it.
CREATE FUNCTION ats_check_station_rows() RETURNS trigger LANGUAGE plpgsql SECURITY DEFINER
  SET search_path = public, pg_temp AS $fn$
DECLARE
  own bigint;
  bad bigint;
BEGIN
  IF NOT ats_is_station_login() THEN RETURN NULL; END IF;
  own := ats_login_station();
  SELECT n.run_id INTO bad FROM new_rows n LEFT JOIN runs r ON r.id = n.run_id
   WHERE r.station_id IS DISTINCT FROM own LIMIT 1;
  IF FOUND THEN
    RAISE EXCEPTION 'login % writes for station % only: % of run id % (another station''s run) refused',
      session_user, coalesce((SELECT name FROM stations WHERE id = own), '(none: not granted)'),
      TG_TABLE_NAME, bad USING ERRCODE = '42501';
  END IF;
  RETURN NULL;
END
$fn$;
CREATE TRIGGER samples_own_station AFTER INSERT ON samples REFERENCING NEW TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();
CREATE TRIGGER chamber_log_own_station AFTER INSERT ON chamber_log REFERENCING NEW TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();
CREATE TRIGGER events_own_station AFTER INSERT ON events REFERENCING NEW TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();
CREATE TRIGGER run_devices_own_station AFTER INSERT ON run_devices REFERENCING NEW TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();
CREATE TRIGGER fit_runs_own_station AFTER INSERT ON fit_runs REFERENCING NEW TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();
CREATE TRIGGER run_parameters_own_station_insert AFTER INSERT ON run_parameters REFERENCING NEW TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();
CREATE TRIGGER run_parameters_own_station_delete AFTER DELETE ON run_parameters REFERENCING OLD TABLE AS new_rows
  FOR EACH STATEMENT EXECUTE FUNCTION ats_check_station_rows();

-- The samples partition of a month, made when missing (stations may not create tables).
CREATE FUNCTION ats_samples_partition(month date) RETURNS text LANGUAGE plpgsql SECURITY DEFINER
  SET search_path = public, pg_temp AS $fn$
DECLARE
  first date := date_trunc('month', month)::date;
  part text := 'samples_' || to_char(first, 'YYYY_MM');
BEGIN
  IF to_regclass(part) IS NULL THEN
    PERFORM pg_advisory_xact_lock(hashtext('ats_samples_partition'));
    IF to_regclass(part) IS NULL THEN
      EXECUTE format('CREATE TABLE %I PARTITION OF samples FOR VALUES FROM (%L) TO (%L)',
                     part, first, (first + interval '1 month')::date);
    END IF;
  END IF;
  RETURN part;
END
$fn$;
REVOKE ALL ON FUNCTION ats_samples_partition(date) FROM PUBLIC;

GRANT SELECT ON ALL TABLES IN SCHEMA public TO ats_station, ats_engineer, ats_exporter;
GRANT INSERT ON lots, devices, runs, run_devices, samples, chamber_log, events, fits, fit_runs,
                coefficient_sets, run_parameters TO ats_station;
GRANT DELETE ON run_parameters TO ats_station;  -- a refit at the station replaces a run's parameters
GRANT INSERT ON coefficient_sets TO ats_exporter;
GRANT EXECUTE ON FUNCTION ats_samples_partition(date) TO ats_station;

-- ---- views: the same names, columns and numbers as the station's schema v3 -----------

CREATE VIEW v_run_summary AS
SELECT r.id AS run_id, r.guid, st.name AS station, r.operator, r.status,
       ats_iso(r.started_at) AS started_at, ats_iso(r.ended_at) AS ended_at,
       round(extract(epoch FROM r.ended_at - r.started_at), 3)::double precision AS duration_s,
       (SELECT count(*) FROM run_devices rd WHERE rd.run_id = r.id) AS device_count,
       (SELECT count(*) FROM samples s WHERE s.run_id = r.id) AS sample_count,
       (SELECT max(s.time_s) FROM samples s WHERE s.run_id = r.id) AS last_sample_time_s,
       (SELECT count(*) FROM events e WHERE e.run_id = r.id) AS event_count,
       (SELECT count(*) FROM events e WHERE e.run_id = r.id AND e.kind = 'fault') AS fault_count,
       r.software_version, r.plan_path
FROM runs r LEFT JOIN stations st ON st.id = r.station_id;

CREATE VIEW v_device_runs AS
SELECT d.serial, d.model, l.name AS lot, r.id AS run_id, r.guid, st.name AS station,
       r.status, ats_iso(r.started_at) AS started_at, ats_iso(r.ended_at) AS ended_at, rd.slot, rd.channel,
       ROW_NUMBER() OVER (PARTITION BY d.id ORDER BY r.started_at, r.id) AS run_index
FROM run_devices rd
JOIN devices d ON d.id = rd.device_id
JOIN runs r ON r.id = rd.run_id
LEFT JOIN lots l ON l.id = d.lot_id
LEFT JOIN stations st ON st.id = r.station_id;

CREATE VIEW v_device_trend AS
SELECT d.serial, d.model, l.name AS lot, st.name AS station, r.id AS run_id, r.guid,
       ats_iso(r.started_at) AS started_at, r.status, p.name AS parameter, p.value, p.sigma, p.unit, p.fit_id,
       ROW_NUMBER() OVER (PARTITION BY p.device_id, p.name ORDER BY r.started_at, r.id) AS run_index
FROM run_parameters p
JOIN devices d ON d.id = p.device_id
JOIN runs r ON r.id = p.run_id
LEFT JOIN lots l ON l.id = d.lot_id
LEFT JOIN stations st ON st.id = r.station_id;

-- Two-pass standard deviations, as on the station (docs/schema.md).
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
GROUP BY d.id, l.id, p.name, m.mean;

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
GROUP BY l.id, p.name, m.mean;

CREATE VIEW v_run_device_samples AS
SELECT s.run_id, d.serial, count(*) AS sample_count,
       min(s.time_s) AS first_time_s, max(s.time_s) AS last_time_s,
       min(coalesce(s.dut_temp_c, s.fixture_temp_c)) AS min_temp_c,
       max(coalesce(s.dut_temp_c, s.fixture_temp_c)) AS max_temp_c,
       avg(s.raw_value) AS mean_raw_value, min(s.raw_unit) AS raw_unit
FROM samples s JOIN devices d ON d.id = s.device_id
GROUP BY s.run_id, d.id;

CREATE VIEW v_events AS
SELECT e.id AS event_id, r.guid, st.name AS station, e.run_id, e.time_s, e.kind,
       e.message, e.detail_json, ats_iso(e.created_at) AS created_at
FROM events e JOIN runs r ON r.id = e.run_id
LEFT JOIN stations st ON st.id = r.station_id;

CREATE VIEW v_coefficient_sets AS
SELECT c.id AS coefficient_set_id, d.serial, c.format, octet_length(c.blob) AS blob_bytes,
       c.exported_by, ats_iso(c.exported_at) AS exported_at, f.id AS fit_id, f.model, f.software_version,
       (SELECT string_agg(r.guid::text, ',' ORDER BY r.id) FROM fit_runs fr JOIN runs r ON r.id = fr.run_id
         WHERE fr.fit_id = f.id) AS run_guids
FROM coefficient_sets c
JOIN devices d ON d.id = c.device_id
JOIN fits f ON f.id = c.fit_id;

CREATE VIEW v_parameter_series AS
SELECT d.id AS device_id, d.serial, d.model, l.name AS lot, st.name AS station,
       r.id AS run_id, r.guid, ats_iso(r.started_at) AS started_at, r.status, r.source,
       p.name AS parameter, p.value, p.sigma, p.unit,
       ROW_NUMBER() OVER (PARTITION BY p.device_id, p.name ORDER BY r.started_at, r.id) AS run_index
FROM run_parameters p
JOIN devices d ON d.id = p.device_id
JOIN runs r ON r.id = p.run_id
LEFT JOIN lots l ON l.id = d.lot_id
LEFT JOIN stations st ON st.id = r.station_id;

CREATE VIEW v_parameter_moving_range AS
SELECT serial, lot, station, parameter, run_index, run_id, started_at, value, unit,
       LAG(value) OVER w AS previous_value,
       abs(value - LAG(value) OVER w) AS moving_range
FROM v_parameter_series
WINDOW w AS (PARTITION BY device_id, parameter ORDER BY run_index);

CREATE VIEW v_device_parameter_imr AS
WITH s AS (SELECT device_id, serial, lot, parameter, unit, value, run_index,
                  abs(value - LAG(value) OVER (PARTITION BY device_id, parameter
                                               ORDER BY run_index)) AS mr
           FROM v_parameter_series),
     m AS (SELECT device_id, parameter, avg(value) AS mean FROM s GROUP BY device_id, parameter)
SELECT s.serial, s.lot, s.parameter, min(s.unit) AS unit, count(*) AS run_count,
       m.mean AS centre,
       CASE WHEN count(*) > 1
            THEN sqrt(sum((s.value - m.mean) * (s.value - m.mean)) / (count(*) - 1)) END AS stddev,
       avg(s.mr) AS mr_bar,
       m.mean + 2.66 * avg(s.mr) AS ucl,
       m.mean - 2.66 * avg(s.mr) AS lcl,
       3.267 * avg(s.mr) AS mr_ucl,
       avg(s.mr) / 1.128 AS sigma_within
FROM s JOIN m ON m.device_id = s.device_id AND m.parameter = s.parameter
GROUP BY s.device_id, s.serial, s.lot, s.parameter, m.mean;

CREATE VIEW v_lot_parameter_summary AS
WITH dev AS (SELECT p.device_id, d.lot_id, p.name, count(*) AS n, avg(p.value) AS mean,
                    min(p.unit) AS unit
             FROM run_parameters p JOIN devices d ON d.id = p.device_id
             WHERE d.lot_id IS NOT NULL GROUP BY p.device_id, d.lot_id, p.name),
     ss AS (SELECT dev.device_id, dev.name, sum((p.value - dev.mean) * (p.value - dev.mean)) AS ss
            FROM run_parameters p JOIN dev ON dev.device_id = p.device_id AND dev.name = p.name
            GROUP BY dev.device_id, dev.name),
     lm AS (SELECT lot_id, name, sum(n * mean) / sum(n) AS mean, avg(mean) AS mean_of_devices
            FROM dev GROUP BY lot_id, name)
SELECT l.name AS lot, dev.name AS parameter,
       min(dev.unit) AS unit,
       count(*) AS device_count, sum(dev.n) AS value_count, lm.mean AS mean,
       CASE WHEN sum(dev.n) > 1
            THEN sqrt((sum(ss.ss) + sum(dev.n * (dev.mean - lm.mean) * (dev.mean - lm.mean)))
                      / (sum(dev.n) - 1)) END AS stddev,
       lm.mean_of_devices AS device_mean,
       CASE WHEN count(*) > 1
            THEN sqrt(sum((dev.mean - lm.mean_of_devices) * (dev.mean - lm.mean_of_devices))
                      / (count(*) - 1)) END AS device_mean_stddev,
       CASE WHEN sum(dev.n) > count(*)
            THEN sqrt(sum(ss.ss) / (sum(dev.n) - count(*))) END AS repeatability_pooled
FROM dev
JOIN ss ON ss.device_id = dev.device_id AND ss.name = dev.name
JOIN lm ON lm.lot_id = dev.lot_id AND lm.name = dev.name
JOIN lots l ON l.id = dev.lot_id
GROUP BY l.id, dev.name, lm.mean, lm.mean_of_devices;

CREATE VIEW v_station_parameter_summary AS
WITH dev AS (SELECT p.device_id, r.station_id, p.name, count(*) AS n, avg(p.value) AS mean,
                    min(p.unit) AS unit
             FROM run_parameters p JOIN runs r ON r.id = p.run_id
             WHERE r.station_id IS NOT NULL GROUP BY p.device_id, r.station_id, p.name),
     ss AS (SELECT dev.device_id, dev.station_id, dev.name,
                   sum((p.value - dev.mean) * (p.value - dev.mean)) AS ss
            FROM run_parameters p JOIN runs r ON r.id = p.run_id
            JOIN dev ON dev.device_id = p.device_id AND dev.station_id = r.station_id
                    AND dev.name = p.name
            GROUP BY dev.device_id, dev.station_id, dev.name),
     sm AS (SELECT station_id, name, sum(n * mean) / sum(n) AS mean, avg(mean) AS mean_of_devices
            FROM dev GROUP BY station_id, name)
SELECT st.name AS station, dev.name AS parameter,
       min(dev.unit) AS unit,
       count(*) AS device_count, sum(dev.n) AS value_count, sm.mean AS mean,
       CASE WHEN sum(dev.n) > 1
            THEN sqrt((sum(ss.ss) + sum(dev.n * (dev.mean - sm.mean) * (dev.mean - sm.mean)))
                      / (sum(dev.n) - 1)) END AS stddev,
       sm.mean_of_devices AS device_mean,
       CASE WHEN count(*) > 1
            THEN sqrt(sum((dev.mean - sm.mean_of_devices) * (dev.mean - sm.mean_of_devices))
                      / (count(*) - 1)) END AS device_mean_stddev,
       CASE WHEN sum(dev.n) > count(*)
            THEN sqrt(sum(ss.ss) / (sum(dev.n) - count(*))) END AS repeatability_pooled
FROM dev
JOIN ss ON ss.device_id = dev.device_id AND ss.station_id = dev.station_id AND ss.name = dev.name
JOIN sm ON sm.station_id = dev.station_id AND sm.name = dev.name
JOIN stations st ON st.id = dev.station_id
GROUP BY st.id, dev.name, sm.mean, sm.mean_of_devices;

GRANT SELECT ON ALL TABLES IN SCHEMA public TO ats_station, ats_engineer, ats_exporter;
)SQL"
