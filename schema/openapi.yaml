openapi: 3.0.3
info:
  title: shearfoil
  version: "1"
  description: |
    Aerodynamic coefficients of airfoils in wind shear (scalar/vector potential panel
    method) as an HTTP job queue. A job is one case (the same JSON document that
    `shearfoil solve` reads); it is queued in a SQLite database, solved by one of at most
    two worker threads, and its result (the same JSON that `shearfoil solve` prints) is
    kept in the database.

    A case may be a single solve, a station in a wind field, or a sweep (an alpha polar,
    or a flight through a wind field at several altitudes); a sweep's result is a table,
    served as JSON or CSV at /v1/jobs/{id}/table and drawn at /v1/jobs/{id}/plot.svg.
    Wind fields (a regular x-z grid of horizontal and vertical wind) can be uploaded once
    (POST /v1/windfields, JSON or CSV) and referenced from cases by id
    (`"field": {"type": "stored", "id": "wf_3"}`).

    A case with `"viscous": {"reynolds": ...}` also gets boundary layers, viscous drag,
    transition and separation (the result's `viscous` object; see the schemas). Bad
    viscous values (reynolds <= 0, ncrit outside 1..15, xtr outside 0..1) are a 422
    naming the field, like any other.

    The case and result documents are JSON Schema draft-07 documents served by this
    API at /v1/schema/case and /v1/schema/result (repository files
    schema/case.schema.json and schema/result.schema.json); they are referenced below
    by those URLs, relative to this document.

    Every error is `application/problem+json` (RFC 9457). With an API token configured
    (`--api-token`), POST and DELETE requests need `Authorization: Bearer <token>` (the
    scheme is case-insensitive); with `--protect-reads` also every GET under /v1/ and
    /metrics (/healthz, /readyz, the page and the schemas stay open).
    While the server drains after SIGTERM, POST answers 503. Any request that needs the
    database answers 503 with Retry-After while the database is locked (SQLite) or cannot
    be reached (PostgreSQL restarting, network); the server reconnects by itself.

    Limits (each with its `shearfoil serve` flag and environment variable):
    - Cost budget: before a case is queued its work is estimated (panels, grid, every
      iteration up to iteration.max, angles or stations) in core-seconds. A case above
      `--max-job-cost` (default 600) is 422 with one error per driving field
      (/panels, /domain/grid, /iteration/max, /sweep/...), each naming the estimate,
      the budget and the flag; a batch whose total exceeds `--max-batch-cost`
      (default 3000) is 422 at the document root.
    - Wall time: one run of a job may take `--job-time-limit` seconds (default 300);
      past it the job is `failed` with "time limit exceeded ..." and keeps its progress.
      Cancel stops a running solve within milliseconds (the solver reads the cancel
      flag inside every long loop of its set-up and iterations; only each of the panel
      system's two LU factorisations, about 0.1 CPU-s at 1200 panels, runs to its end). A shutdown that interrupts a job counts as one of
      its attempts: after 3 the job is `failed`.
    - Connections: a whole request (head and body) must arrive within
      `--request-timeout` seconds of its first byte (default 20), else 408 and the
      connection is closed; a request head above 64 KiB is 431. A client address may
      hold `--max-client-connections` connections (default 64), all clients
      `--max-connections` (default 512): at the cap a new connection closes the oldest
      connection that has no request being handled (503 with Retry-After only when every
      one is busy). Idle connections hold no handler thread; idle keep-alive connections
      are closed after 2 s, and at once when the handler threads are nearly all busy.
      At most a quarter of the handler threads (`--http-threads`, default 64) wait in a
      long poll (`?wait=`); beyond that a GET answers at once with the current status.
    - Browser safety: the Host header must name the server (its bound address, a
      loopback name when bound to loopback, any IP literal when bound to all addresses,
      or a name given with `--public-name`), else 403; a POST or DELETE whose Origin is
      present and not the server's own (or whose Sec-Fetch-Site is cross-site) is 403.
      Requests without Origin (curl, scripts) are unaffected, whatever their
      Content-Type.
    - Errors: a 422 lists at most the first 100 errors; `errors_total` then counts them
      (a batch stops collecting after 1000). Ids are canonical (no leading zeros, no
      percent-encoding): `/v1/jobs/00001` is 404. A method the server does not know
      (PROPFIND, ...) is 501; a known one on the wrong route 405. A number beyond the
      range of a double (`1e400`) is 400, its echo truncated to 120 characters.
    - A second server cannot bind a port that is in use (no SO_REUSEPORT): it exits with
      status 1 and one line on stderr.
    - Storage: the stored wind fields may total `--windfield-quota-mb` megabytes of JSON
      (default 1024, 0: no quota); an upload beyond it is 507 `windfield-quota-exceeded`
      with `stored_bytes`, `adding_bytes` and `quota_bytes`. A write that fails because
      the database cannot grow is 507 `storage-full`; from then on /readyz also needs
      64 KiB of room and is 503 `database-full` until there is space again.
    - SQLite write lock: a write waits at most `--db-lock-timeout` seconds (default 1) in
      all for the database's write lock (held by another process, or by this server's
      other writers), then answers 503 `database-busy` with Retry-After instead of
      queueing.
    - Idempotency-Key: 1..255 printable ASCII characters; an empty or longer key is 400.
      A key whose jobs were deleted is forgotten with them: reusing it creates new jobs.
    - Cursors are position hints, not credentials: not signed; a well-formed value the
      server did not issue starts the page elsewhere (it shows nothing a listing from the
      start would not), a malformed one is 400.
  license:
    name: see the repository
servers:
  - url: /
security: []
tags:
  - name: jobs
  - name: windfields
  - name: contract
  - name: operations
paths:
  /v1/jobs:
    post:
      tags: [jobs]
      summary: Submit one case
      description: |
        Validates the case against the case schema and queues it. The queue priority is
        the case's `priority` member (higher first), or the `priority` query parameter,
        which overrides it. Within a priority the queue is fair between clients: a
        client is the bearer token it sent (all holders of one token are one client),
        else its address; clients with queued jobs take turns, one job each, and a
        client's own jobs run oldest first, so another client's 1000-job batch delays a
        single job by a few claims, not by the batch. With an `Idempotency-Key`, the
        same key with the same body (compared as JSON, not as bytes) answers 200 with the
        job created the first time; the same key with a different body answers 409.
        A stored wind field (`onset.field.type = "stored"`) is looked up now: an unknown id
        is a 422 naming `/onset/field/id`.
      operationId: submitJob
      security: [{}, {bearer: []}]
      parameters:
        - $ref: '#/components/parameters/IdempotencyKey'
        - $ref: '#/components/parameters/Priority'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: './schema/case'
      responses:
        '202':
          description: Queued.
          headers:
            Location:
              description: /v1/jobs/{id}
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Created'}
        '200':
          description: Replay of an earlier submission with the same Idempotency-Key and body.
          headers:
            Location:
              schema: {type: string}
            Idempotent-Replayed:
              schema: {type: string, enum: ['true']}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Created'}
        '400': {$ref: '#/components/responses/Malformed'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '409': {$ref: '#/components/responses/Conflict'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '415': {$ref: '#/components/responses/Multipart'}
        '422': {$ref: '#/components/responses/Invalid'}
        '503': {$ref: '#/components/responses/Unavailable'}
        '507': {$ref: '#/components/responses/StorageFull'}
    get:
      tags: [jobs]
      summary: List jobs, newest first
      description: |
        Cursor pagination: pass `next_cursor` of one page as `cursor` to get the next
        (older) page. The last page has no `next_cursor`. A walk visits every job that
        existed when it started exactly once, whatever is submitted meanwhile.
      operationId: listJobs
      parameters:
        - name: status
          in: query
          schema: {$ref: '#/components/schemas/Status'}
        - name: limit
          in: query
          schema: {type: integer, minimum: 1, maximum: 200, default: 50}
        - name: cursor
          in: query
          description: |
            A position hint: pass back a `next_cursor` this server returned. It is not
            authenticated; a well-formed value the server did not issue is accepted and
            simply starts the page at another position (it grants nothing a listing from
            the start would not). A malformed one is 400.
          schema: {type: string}
      responses:
        '200':
          description: One page.
          content:
            application/json:
              schema:
                type: object
                required: [jobs]
                properties:
                  jobs:
                    type: array
                    items: {$ref: '#/components/schemas/Job'}
                  next_cursor: {type: string}
        '400': {$ref: '#/components/responses/BadParameter'}
  /v1/jobs:batch:
    post:
      tags: [jobs]
      summary: Submit several cases, all or nothing
      description: |
        An array of 1..1000 cases. If any case is invalid, nothing is queued and the 422
        lists every failing field with pointers into the array ("/3/panels",
        "/1/onset/field/id" for an unknown stored wind field). Honours
        `Idempotency-Key` and `priority` like POST /v1/jobs. The batch's jobs queue as
        one client's (POST /v1/jobs: they take turns with other clients' jobs of the
        same priority).
      operationId: submitBatch
      security: [{}, {bearer: []}]
      parameters:
        - $ref: '#/components/parameters/IdempotencyKey'
        - $ref: '#/components/parameters/Priority'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: array
              minItems: 1
              maxItems: 1000
              items: {$ref: './schema/case'}
      responses:
        '202':
          description: All queued, in request order.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/CreatedBatch'}
        '200':
          description: Replay (same Idempotency-Key and body).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/CreatedBatch'}
        '400': {$ref: '#/components/responses/Malformed'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '409': {$ref: '#/components/responses/Conflict'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '422': {$ref: '#/components/responses/Invalid'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /v1/jobs/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: A job's status, timestamps, attempts, progress and error
      description: |
        While the job is queued or running the answer carries `Retry-After: 1`. With
        `wait=S` the request is held until the job finishes or S seconds pass (long poll).
      operationId: getJob
      parameters:
        - name: wait
          in: query
          schema: {type: number, minimum: 0, maximum: 30, default: 0}
      responses:
        '200':
          description: The job, with its normalised case.
          headers:
            Retry-After:
              description: Present while queued or running.
              schema: {type: integer}
          content:
            application/json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/Job'
                  - type: object
                    properties:
                      case: {$ref: './schema/case'}
        '400': {$ref: '#/components/responses/BadParameter'}
        '404': {$ref: '#/components/responses/NotFound'}
    delete:
      tags: [jobs]
      summary: Remove a finished job and its result
      operationId: deleteJob
      security: [{}, {bearer: []}]
      responses:
        '204': {description: Removed.}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409':
          description: The job is queued or running (cancel it first); `job_status` says which.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
  /v1/jobs/{id}/result:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: The result document of a succeeded job
      description: |
        Exactly what `shearfoil solve` prints for the same case. A sweep canceled while
        running keeps the rows it finished: its result is served too (`status: canceled`,
        the unfinished rows with status "canceled"); any other canceled job answers 409.
      operationId: getResult
      responses:
        '200':
          description: The result.
          content:
            application/json:
              schema: {$ref: './schema/result'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
  /v1/jobs/{id}/cp:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: Surface pressure coefficients, upper and lower, leading edge to trailing edge
      description: |
        JSON by default; CSV with `Accept: text/csv` or `?format=csv`. Single and station
        cases only: for a sweep (polar, flight) the answer is 404 `not-a-single-case`
        pointing at /table.
      operationId: getCp
      parameters:
        - name: format
          in: query
          schema: {type: string, enum: [json, csv]}
      responses:
        '200':
          description: The distribution.
          content:
            application/json:
              schema:
                type: object
                required: [id, upper, lower]
                properties:
                  id: {type: string}
                  upper: {$ref: '#/components/schemas/Surface'}
                  lower: {$ref: '#/components/schemas/Surface'}
            text/csv:
              schema:
                type: string
                description: 'Header "surface,x,y,cp", then one row per control point, upper surface first; CRLF line ends.'
        '400': {$ref: '#/components/responses/BadParameter'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
  /v1/jobs/{id}/cp.svg:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: Cp plot (-Cp up, x/c to the right), a standalone SVG document
      description: Single and station cases only (404 `not-a-single-case` for a sweep).
      operationId: getCpPlot
      responses:
        '200':
          description: The plot.
          content:
            image/svg+xml:
              schema: {type: string}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
  /v1/jobs/{id}/shape.dat:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: The paneled shape as a Selig .dat file (XFOIL LOAD, airfoiltools)
      description: |
        Single and station cases only (404 `not-a-single-case` for a sweep). A name line
        ("NACA 2412 (100 panels, shearfoil)"), then one "x y" line per panel node in chords,
        8 decimals, from the trailing edge over the upper surface to the leading edge and
        back along the lower surface. `shearfoil solve --shape-dat CASE.json` prints the same.
      operationId: getShapeDat
      responses:
        '200':
          description: The coordinates.
          content:
            text/plain:
              schema: {type: string}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
  /v1/jobs/{id}/bl:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: Boundary layers of a viscous case, per surface from the stagnation point to the trailing edge
      description: |
        JSON by default: the result's `viscous` object (result.schema.json#/definitions/viscous:
        status, cd, cd_friction, cd_pressure, transition, separation and the per-station arrays
        x, s, ue, ue_inviscid, dstar, theta, h, cf, n, state of `upper` and `lower`) plus `id`.
        CSV with `Accept: text/csv` or `?format=csv`: header
        "surface,x,s,ue,dstar,theta,h,cf,n,state", one row per station, upper surface first
        (LF line ends; the same as `shearfoil solve --bl-csv CASE.json`). Single and station
        cases only (404 `not-a-single-case` for a sweep); 404 `not-viscous` when the case had
        no `viscous` object.
      operationId: getBoundaryLayers
      parameters:
        - name: format
          in: query
          schema: {type: string, enum: [json, csv]}
      responses:
        '200':
          description: The boundary layers.
          content:
            application/json:
              schema:
                type: object
                required: [id, status, upper, lower]
                properties:
                  id: {type: string}
                  status: {type: string, enum: [ok, separated, failed]}
                  upper: {type: object}
                  lower: {type: object}
            text/csv:
              schema: {type: string}
        '400': {$ref: '#/components/responses/BadParameter'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
  /v1/jobs/{id}/cancel:
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      tags: [jobs]
      summary: Cancel a job
      description: |
        A queued job is canceled at once (200). A running job stops at its next iteration
        (202, `cancel_requested: true`). Canceling a canceled job is a no-op (200); a
        succeeded or failed job answers 409. No request body is needed.
      operationId: cancelJob
      security: [{}, {bearer: []}]
      responses:
        '200':
          description: Canceled.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '202':
          description: Cancel requested; the job is still running.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409':
          description: Already finished; `job_status` says how.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /v1/jobs/{id}/table:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: The table of a sweep (polar or flight)
      description: |
        The result's `table`: JSON by default, CSV with `?format=csv` or `Accept: text/csv`
        (a header line of the column names, then one line per row; RFC 4180 quoting, CRLF
        line ends, null as an empty field, numbers in shortest round-trip form) served as an
        attachment `job-{id}.csv`. Polar columns: alpha_deg, cl, cd, cm_le, cm_c4,
        converged, iterations, status, message. A polar's CSV reads like XFOIL's polar
        files: first a block of `#` comment lines (shearfoil version, airfoil, panels,
        onset, draft, viscous settings, the axes of the coefficients), then a header of
        symbols with units in ASCII (`alpha (deg)`, `Cl`, `Cd`, `Cm_le`, `Cm_c/4`,
        `Cl' (V_air)`, `q (V_air)`, `theta (deg)`, converged, iterations, status,
        message). A flight's CSV header is the column names. Flight columns: altitude, station, x,
        wind_u, wind_w, local_speed, flow_angle_deg, cl_prime, cm_le_prime, cm_c4_prime
        (referenced to V_air), cl, cd, cm_le, cm_c4 (to the local speed), converged, status,
        message and, with compare_uniform, cl_prime_uniform, cm_le_prime_uniform,
        cm_c4_prime_uniform; rows altitude-major; `units` names the unit of each
        dimensional column. A failed row has its status and message and null numbers.
        404 for an unknown job and for a single or station case (`not-a-sweep`: its
        coefficients are in /result); 409 while queued or running (with Retry-After), when
        failed, or when canceled before any row was kept.
      operationId: getTable
      parameters:
        - name: format
          in: query
          schema: {type: string, enum: [json, csv]}
      responses:
        '200':
          description: The table (of a succeeded sweep, or the kept rows of a canceled one).
          headers:
            Content-Disposition:
              description: 'CSV only: attachment; filename="job-{id}.csv"'
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Table'}
            text/csv:
              schema: {type: string}
        '400': {$ref: '#/components/responses/BadParameter'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
  /v1/jobs/{id}/plot.svg:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      summary: The plot of a sweep, a standalone SVG document
      description: |
        Two stacked panels with axes, ticks, labels and a legend. Flight: Cl' and Cm_le'
        (referenced to V_air) against x, one solid curve per altitude, dashed curves for the
        uniform-centre-wind comparison when the sweep has it (`<g class="series">` /
        `<g class="series dashed">` groups, one polyline per unbroken run; a failed
        station breaks its curve). Polar: Cl, and Cm_le beside Cm_c/4, against alpha. Same 404/409 rules
        as /table.
      operationId: getSweepPlot
      responses:
        '200':
          description: The plot.
          content:
            image/svg+xml:
              schema: {type: string}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
  /v1/plots/cp.svg:
    get:
      tags: [jobs]
      summary: Several single cases' surface Cp in one SVG
      description: |
        The Cp of each listed job against x/c (Cp axis reversed, suction up), one colour
        per job, upper surfaces solid and lower surfaces dashed; the legend names each job
        by its one-line description ("job 3: NACA 2412 · uniform · α 4°"), so uniform and
        sheared flow can be compared in one picture. Every error names the `jobs`
        parameter (`errors[0].parameter`): 400 when it is missing, malformed, repeats an
        id or lists more than 8 jobs; 404 when a job does not exist; 409 when a job has
        not succeeded (Retry-After while it is queued or running); 422 when a job is a
        sweep (its plot is /v1/jobs/{id}/plot.svg, polars overlay at /v1/plots/polar.svg).
      operationId: getCpOverlay
      parameters:
        - $ref: '#/components/parameters/OverlayJobs'
      responses:
        '200':
          description: The plot.
          content:
            image/svg+xml:
              schema: {type: string}
        '400': {$ref: '#/components/responses/BadParameter'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '422':
          description: A listed job is not a single case.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
  /v1/plots/polar.svg:
    get:
      tags: [jobs]
      summary: Several polar sweeps in one SVG
      description: |
        Cl against alpha, and Cm_c/4 (solid) with Cm_le (dashed), one colour per job,
        the legend naming each job by its description. Errors as /v1/plots/cp.svg; 422
        when a job is a single case or a flight.
      operationId: getPolarOverlay
      parameters:
        - $ref: '#/components/parameters/OverlayJobs'
      responses:
        '200':
          description: The plot.
          content:
            image/svg+xml:
              schema: {type: string}
        '400': {$ref: '#/components/responses/BadParameter'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotReady'}
        '422':
          description: A listed job is not a polar sweep.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
  /v1/windfields:
    post:
      tags: [windfields]
      summary: Store a wind field (JSON or CSV)
      description: |
        A regular grid of wind on a vertical x-z corridor, stored in the database and
        referenced from cases by the returned id. Stored fields never change.

        `application/json` (or any `+json` type, or no Content-Type): the document
        `{name?, units?: {length: m|ft, speed: m/s|ft/s|kt}, x0, z0, dx, dz, nx, nz, u, w}`
        with `u` and `w` of nx*nz values each, x fastest (node (i, j) at
        (x0 + i dx, z0 + j dz) is value j*nx + i). Units default to m and m/s.

        `text/csv` (or `application/csv`): a header naming the columns x, z, u, w (any
        order, any case), then one line per node in any order; lines starting with `#`
        are comments. The grid is inferred from the distinct x and z values, which must be
        equally spaced, with every node exactly once. Units: a comment line
        `# units: length ft, speed kt` (what `shearfoil windfield --csv` writes) states the
        file's units; the query's `length` and `speed` may repeat them, and a query unit
        that contradicts the comment is a 422 at /units/length or /units/speed. Without
        either the units are m and m/s, the default of every wind-field document and of a
        case's onset.units. The name comes from the query (`?name=...`).

        Limits: 2 <= nx, nz; nx*nz <= 250000; dx, dz > 0; every value finite; the body at
        most 16 MiB (16777216 bytes; this limit is separate from --max-body, which applies
        to jobs).
      operationId: postWindField
      security: [{}, {bearer: []}]
      parameters:
        - {name: length, in: query, description: 'CSV only: the unit of x and z (default: the file''s units comment, else m).', schema: {type: string, enum: [m, ft]}}
        - {name: speed, in: query, description: 'CSV only: the unit of u and w (default: the file''s units comment, else m/s).', schema: {type: string, enum: [m/s, ft/s, kt]}}
        - {name: name, in: query, description: 'CSV only: a name for the field.', schema: {type: string}}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/WindFieldDocument'}
          text/csv:
            schema: {type: string}
      responses:
        '201':
          description: Stored.
          headers:
            Location:
              description: /v1/windfields/{id}
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/WindFieldMeta'}
        '400':
          description: |
            The body is not JSON (`malformed-json`), or not CSV text at all (`malformed-csv`:
            empty, NUL bytes, not UTF-8, an unclosed quoted field).
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '413':
          description: The body is larger than 16 MiB.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '415':
          description: Any Content-Type but JSON or CSV (multipart/form-data included).
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '422':
          description: |
            The field is invalid; `errors` lists each failure with a JSON pointer into the
            body ("/u", "/w/17", "/nx"), or for CSV "/csv/line/N" (the line) or "/csv" (the
            whole grid), and "/units/length", "/units/speed", "/name" for the query values.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
        '507':
          description: |
            The stored fields would exceed `--windfield-quota-mb` (`windfield-quota-exceeded`,
            with `stored_bytes`, `adding_bytes`, `quota_bytes`), or the database cannot grow
            (`storage-full`).
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
    get:
      tags: [windfields]
      summary: List stored wind fields, newest first (metadata only)
      description: |
        Cursor pagination, as GET /v1/jobs: pass `next_cursor` of one page as `cursor` to
        get the next (older) page; the last page has no `next_cursor`. A walk visits every
        field that existed when it started exactly once, whatever is uploaded meanwhile.
      operationId: listWindFields
      parameters:
        - name: limit
          in: query
          schema: {type: integer, minimum: 1, maximum: 200, default: 50}
        - name: cursor
          in: query
          description: A `next_cursor` this server returned (a malformed one is 400).
          schema: {type: string}
      responses:
        '200':
          description: One page.
          content:
            application/json:
              schema:
                type: object
                required: [items, total]
                properties:
                  items:
                    type: array
                    items: {$ref: '#/components/schemas/WindFieldMeta'}
                  total: {type: integer, description: Fields stored in all.}
                  next_cursor: {type: string}
        '400': {$ref: '#/components/responses/BadParameter'}
  /v1/windfields/{id}:
    parameters:
      - name: id
        in: path
        required: true
        schema: {type: string, pattern: '^wf_[1-9][0-9]*$'}
    get:
      tags: [windfields]
      summary: A stored wind field, in full
      description: |
        The normalized document as stored (units filled in) with `id`, `created_at` and
        `links` added; it can be POSTed back as it is.
      operationId: getWindField
      responses:
        '200':
          description: The field.
          content:
            application/json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/WindFieldDocument'
                  - type: object
                    required: [id, created_at, links]
                    properties:
                      id: {type: string}
                      created_at: {type: string, format: date-time}
                      links: {type: object, properties: {self: {type: string}}}
        '404':
          description: No wind field with this id (`windfield-not-found`).
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
    delete:
      tags: [windfields]
      summary: Delete a stored wind field
      description: |
        Removes the field and its document (SQLite files created since this operation
        exists give the pages back to the file system at the next checkpoint). Refused
        while a queued or running job names the field; a job submitted at the moment the
        field is deleted fails when it runs ("no wind field with this id").
      operationId: deleteWindField
      responses:
        '204':
          description: Deleted.
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          description: No wind field with this id (`windfield-not-found`).
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '409':
          description: |
            Queued or running jobs name the field (`windfield-in-use`); `jobs` lists up to 10
            of their ids. Cancel them or wait until they finish.
          content:
            application/problem+json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/Problem'
                  - type: object
                    properties:
                      jobs: {type: array, items: {type: string}, maxItems: 10}
        '503': {$ref: '#/components/responses/Unavailable'}
  /v1/schema/case:
    get:
      tags: [contract]
      summary: JSON Schema (draft-07) of a case
      operationId: getCaseSchema
      responses:
        '200':
          description: The schema.
          content:
            application/schema+json:
              schema: {type: object}
  /v1/schema/result:
    get:
      tags: [contract]
      summary: JSON Schema (draft-07) of a result
      operationId: getResultSchema
      responses:
        '200':
          description: The schema.
          content:
            application/schema+json:
              schema: {type: object}
  /v1/openapi.yaml:
    get:
      tags: [contract]
      summary: This document
      operationId: getOpenApi
      responses:
        '200':
          description: OpenAPI 3.0.
          content:
            application/yaml:
              schema: {type: string}
  /healthz:
    get:
      tags: [operations]
      summary: The process is up
      operationId: healthz
      responses:
        '200':
          description: Up.
          content:
            application/json:
              schema:
                type: object
                properties:
                  status: {type: string, enum: [ok]}
  /readyz:
    get:
      tags: [operations]
      summary: The database is reachable and writable and the server is not draining
      operationId: readyz
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema:
                type: object
                properties:
                  status: {type: string, enum: [ready]}
        '503':
          description: |
            Draining (`draining`), the database cannot be written (`database-not-writable`:
            locked past `--db-lock-timeout`, unreachable), or, after a write failed for lack
            of space, has no room for 64 KiB (`database-full`). With Retry-After.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
  /metrics:
    get:
      tags: [operations]
      summary: Prometheus text exposition
      description: |
        shearfoil_jobs{status}, shearfoil_queue_depth, shearfoil_workers_busy,
        shearfoil_jobs_finished_total{outcome}, shearfoil_solve_seconds (histogram),
        shearfoil_http_requests_total{route,method,code}, shearfoil_http_request_seconds
        (histogram); the processes sharing the job store with a heartbeat in the last 15 s
        (API servers and `shearfoil worker` processes on PostgreSQL; this process alone on
        SQLite): shearfoil_processes{role} (role api, api+worker, worker),
        shearfoil_process_heartbeat_age_seconds{process,role,host},
        shearfoil_process_workers{process}, shearfoil_process_workers_busy{process}.
      operationId: metrics
      responses:
        '200':
          description: Metrics.
          content:
            text/plain:
              schema: {type: string}
  /:
    get:
      tags: [operations]
      summary: The web page (web/index.html); other files of web/ are served at /<path>
      operationId: webPage
      responses:
        '200':
          description: The page.
          content:
            text/html:
              schema: {type: string}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Required on POST and DELETE when the server has an API token.
  parameters:
    OverlayJobs:
      name: jobs
      in: query
      required: true
      description: 1 to 8 distinct job ids, comma-separated (`1,2,3`).
      schema: {type: string, pattern: '^[1-9][0-9]*(,[1-9][0-9]*){0,7}$'}
      example: '1,2'
    JobId:
      name: id
      in: path
      required: true
      schema: {type: string, pattern: '^[1-9][0-9]*$'}
    IdempotencyKey:
      name: Idempotency-Key
      in: header
      description: 1..255 printable ASCII characters chosen by the client.
      schema: {type: string, minLength: 1, maxLength: 255}
    Priority:
      name: priority
      in: query
      description: Overrides the case's `priority` (higher runs first; within a priority, clients take turns).
      schema: {type: integer, minimum: -100, maximum: 100}
  schemas:
    Status:
      type: string
      enum: [queued, running, succeeded, failed, canceled]
    Links:
      type: object
      properties:
        self: {type: string}
        result: {type: string}
        cp: {type: string}
        cp_csv: {type: string}
        cp_svg: {type: string, description: Single and station cases.}
        shape_dat: {type: string, description: Single and station cases; the paneled shape as a Selig .dat file.}
        table: {type: string, description: Sweeps (polar, flight).}
        table_csv: {type: string, description: Sweeps.}
        plot_svg: {type: string, description: Sweeps.}
        cancel: {type: string}
    Created:
      type: object
      required: [id, status, links]
      properties:
        id: {type: string}
        status: {$ref: '#/components/schemas/Status'}
        links: {$ref: '#/components/schemas/Links'}
    CreatedBatch:
      type: object
      required: [jobs]
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/Created'}
    Kind:
      type: string
      enum: [single, station, polar, flight]
      description: |
        single: one solve; station: one solve at a station of a wind field; polar: a list of
        angles; flight: stations along a path at one or more altitudes.
    Job:
      type: object
      required: [id, kind, status, priority, attempts, created_at, updated_at, cancel_requested, links]
      properties:
        id: {type: string}
        kind: {$ref: '#/components/schemas/Kind'}
        status: {$ref: '#/components/schemas/Status'}
        name: {type: string, description: "The case's name, when it has one."}
        description: {type: string, description: "One line naming the case for job lists: airfoil, onset type, a draft, and the angle of attack, the polar's range or \"flight\" (\"NACA 2412 · uniform · α 4°\")."}
        priority: {type: integer}
        attempts:
          type: integer
          description: |
            Times a worker has started the job. A job interrupted by a crash runs again;
            after 3 attempts it fails. A job interrupted by a graceful shutdown is given
            its attempt back.
        created_at: {type: string, format: date-time}
        updated_at: {type: string, format: date-time}
        started_at: {type: string, format: date-time}
        finished_at: {type: string, format: date-time}
        cancel_requested: {type: boolean}
        progress:
          type: object
          description: |
            While running, updated at most every 0.2 s. Single and station cases: the
            rotational iteration (`iteration`, `residual`, `max_iterations`). Sweeps: `done`
            of `total` stations (flight) or angles (polar).
          properties:
            iteration: {type: integer}
            residual: {type: number, description: 'max |delta gamma| of the last iteration'}
            max_iterations: {type: integer}
            done: {type: integer}
            total: {type: integer}
            unit: {type: string, enum: [stations, angles]}
        error: {type: string, description: Why the job failed (failed jobs only).}
        summary:
          type: object
          description: |
            Coefficients of a succeeded single or station job; for a sweep (also a canceled
            one that kept rows) `kind`, `rows` and `failed_rows` (rows without numbers)
            instead of the coefficients.
          properties:
            kind: {$ref: '#/components/schemas/Kind'}
            rows: {type: integer}
            failed_rows: {type: integer}
            cl: {type: number}
            cd: {type: number}
            cm_le: {type: number}
            cm_c4: {type: number}
            converged: {type: boolean}
            iterations: {type: integer}
        solve_ms: {type: number, description: Wall time of the solve, milliseconds.}
        links: {$ref: '#/components/schemas/Links'}
    Table:
      type: object
      required: [id, kind, status, columns, units, rows]
      properties:
        id: {type: string, description: The job's id.}
        kind: {type: string, enum: [polar, flight]}
        status: {type: string, description: The result's status (ok, or canceled for kept rows).}
        columns: {type: array, items: {type: string}}
        units: {type: object, additionalProperties: {type: string}}
        rows:
          type: array
          items:
            type: array
            items: {nullable: true, oneOf: [{type: number}, {type: string}, {type: boolean}]}
    WindFieldDocument:
      type: object
      required: [x0, z0, dx, dz, nx, nz, u, w]
      properties:
        name: {type: string}
        units:
          type: object
          properties:
            length: {type: string, enum: [m, ft], default: m}
            speed: {type: string, enum: [m/s, ft/s, kt], default: m/s}
        x0: {type: number}
        z0: {type: number}
        dx: {type: number, exclusiveMinimum: true, minimum: 0}
        dz: {type: number, exclusiveMinimum: true, minimum: 0}
        nx: {type: integer, minimum: 2}
        nz: {type: integer, minimum: 2}
        u: {type: array, items: {type: number}, maxItems: 250000, description: 'Horizontal wind, nx*nz values, x fastest.'}
        w: {type: array, items: {type: number}, maxItems: 250000, description: 'Vertical wind (up positive), nx*nz values.'}
    WindFieldMeta:
      type: object
      required: [id, name, units, nx, nz, nodes, x0, z0, dx, dz, x_max, z_max, created_at, links]
      properties:
        id: {type: string, description: '"wf_<n>"'}
        name: {type: string}
        units:
          type: object
          properties:
            length: {type: string}
            speed: {type: string}
        nx: {type: integer}
        nz: {type: integer}
        nodes: {type: integer, description: nx*nz}
        x0: {type: number}
        z0: {type: number}
        dx: {type: number}
        dz: {type: number}
        x_max: {type: number, description: x0 + (nx-1) dx, in the field's length unit}
        z_max: {type: number, description: z0 + (nz-1) dz}
        created_at: {type: string, format: date-time}
        links: {type: object, properties: {self: {type: string}}}
    Surface:
      type: object
      required: [x, y, cp]
      properties:
        x: {type: array, items: {type: number}}
        y: {type: array, items: {type: number}}
        cp: {type: array, items: {type: number}}
    Problem:
      type: object
      description: RFC 9457 problem details.
      required: [type, title, status, detail]
      properties:
        type: {type: string, description: 'urn:shearfoil:problem:<kind>'}
        title: {type: string}
        status: {type: integer}
        detail: {type: string}
        errors:
          type: array
          description: |
            Validation errors, one per failing field, with an RFC 6901 JSON pointer into
            the submitted document; query-parameter errors name the `parameter` instead.
          items:
            type: object
            properties:
              pointer: {type: string}
              parameter: {type: string}
              message: {type: string}
        job_status:
          $ref: '#/components/schemas/Status'
  responses:
    Malformed:
      description: The body is not JSON (or nests deeper than 64 levels).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    BadParameter:
      description: A query parameter is invalid.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unauthorized:
      description: A token is configured and the request did not carry it.
      headers:
        WWW-Authenticate:
          schema: {type: string}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    NotFound:
      description: |
        No such job or resource (`job-not-found`, `not-found`); for /table and /plot.svg of a
        single or station case `not-a-sweep`, for /cp and /cp.svg of a sweep
        `not-a-single-case`.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Conflict:
      description: The Idempotency-Key was used before with a different body.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    NotReady:
      description: The job has no result (queued, running, failed or canceled); `job_status` says which.
      headers:
        Retry-After:
          description: Present while queued or running.
          schema: {type: integer}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    TooLarge:
      description: The body is larger than --max-body (jobs) or 16 MiB (wind fields).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Multipart:
      description: The body was sent as multipart/form-data; send the JSON document itself (any other Content-Type is read as JSON).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Invalid:
      description: The case does not match the schema; `errors` lists every failing field.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unavailable:
      description: |
        Draining after SIGTERM, or the database is locked (SQLite: the write lock not free
        within `--db-lock-timeout`) or unreachable; see Retry-After.
      headers:
        Retry-After:
          schema: {type: integer}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    StorageFull:
      description: The database cannot grow (disk full).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
