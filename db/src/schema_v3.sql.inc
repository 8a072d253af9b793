// schema_v3.sql.inc — migration 3: trend / SPC views and the indexes behind
// `ats trend` (see docs/schema.md "Views (v3)" and docs/spc.md).
R"SQL(
-- Indexes: a lot's or a station's series of one parameter, and --since.
CREATE INDEX ix_run_parameters_name_device ON run_parameters(name, device_id, run_id);

-- One row per run x device x parameter, with where and when it was measured.
-- run_index: 1 = the device's first run with this parameter (by started_at, run id).
CREATE VIEW v_parameter_series AS
SELECT d.id AS device_id, d.serial, d.model, l.name AS lot, st.name AS station,
       r.id AS run_id, r.guid, r.started_at, r.status, r.source,
       p.name AS parameter, p.value, p.sigma, p.unit,
       ROW_NUMBER() OVER (PARTITION BY p.device_id, p.name ORDER BY r.started_at, r.id) AS run_index
FROM run_parameters p
JOIN devices d ON d.id = p.device_id
JOIN runs r ON r.id = p.run_id
LEFT JOIN lots l ON l.id = d.lot_id
LEFT JOIN stations st ON st.id = r.station_id;

-- Moving range of each device's series: |x_i - x_(i-1)|, NULL for its first run.
CREATE VIEW v_parameter_moving_range AS
SELECT serial, lot, station, parameter, run_index, run_id, started_at, value, unit,
       LAG(value) OVER w AS previous_value,
       abs(value - LAG(value) OVER w) AS moving_range
FROM v_parameter_series
WINDOW w AS (PARTITION BY device_id, parameter ORDER BY run_index);

-- I-MR chart of each device with ALL its runs as the baseline (docs/spc.md):
-- centre = mean, mr_bar = mean moving range, ucl/lcl = centre +/- 2.66 mr_bar,
-- mr_ucl = 3.267 mr_bar, sigma_within = mr_bar / 1.128. Two-pass stddev.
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
GROUP BY s.device_id, s.parameter;

-- Per lot: all values (mean, stddev), the per-device means (their count, mean and
-- stddev: the observations `ats trend --compare lot` tests), and the pooled
-- within-device (run-to-run) standard deviation sqrt(sum SS_device / sum(n_device - 1)).
CREATE VIEW v_lot_parameter_summary AS
WITH dev AS (SELECT p.device_id, d.lot_id, p.name, count(*) AS n, avg(p.value) AS mean,
                    min(p.unit) AS unit
             FROM run_parameters p JOIN devices d ON d.id = p.device_id
             WHERE d.lot_id IS NOT NULL GROUP BY p.device_id, p.name),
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
GROUP BY dev.lot_id, dev.name;

-- Per station: the same, with a device's "mean" taken over its runs on that station.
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
GROUP BY dev.station_id, dev.name;
)SQL"
