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

    The case and result documents are JSON Schema draft-07 documents served by this
    API at /v1/schema/case and /v1/schema/result (repository files
    schema/case.schema.json and schema/result.schema.json); they are referenced below
    by those URLs, relative to this document.

    Every error is `application/problem+json` (RFC 9457). With an API token configured
    (`--api-token`), POST and DELETE requests need `Authorization: Bearer <token>`.
    While the server drains after SIGTERM, POST answers 503.
  license:
    name: see the repository
servers:
  - url: /
security: []
tags:
  - name: jobs
  - name: contract
  - name: operations
paths:
  /v1/jobs:
    post:
      tags: [jobs]
      summary: Submit one case
      description: |
        Validates the case against the case schema and queues it. The queue priority is
        the case's `priority` member (higher first; ties run oldest first), or the
        `priority` query parameter, which overrides it. With an `Idempotency-Key`, the
        same key with the same body (compared as JSON, not as bytes) answers 200 with the
        job created the first time; the same key with a different body answers 409.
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
          description: Opaque; only values this server returned are accepted.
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
        lists every failing field with pointers into the array ("/3/panels"). Honours
        `Idempotency-Key` and `priority` like POST /v1/jobs.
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
      description: Exactly what `shearfoil solve` prints for the same case.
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
      description: "JSON by default; CSV with `Accept: text/csv` or `?format=csv`."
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
      operationId: getCpPlot
      responses:
        '200':
          description: The plot.
          content:
            image/svg+xml:
              schema: {type: string}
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
      summary: The database is writable and the server is not draining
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
        '503': {$ref: '#/components/responses/Unavailable'}
  /metrics:
    get:
      tags: [operations]
      summary: Prometheus text exposition
      description: |
        shearfoil_jobs{status}, shearfoil_queue_depth, shearfoil_workers_busy,
        shearfoil_jobs_finished_total{outcome}, shearfoil_solve_seconds (histogram),
        shearfoil_http_requests_total{route,method,code}, shearfoil_http_request_seconds
        (histogram).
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
      description: Overrides the case's `priority` (higher runs first).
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
        cp_svg: {type: string}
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
    Job:
      type: object
      required: [id, status, priority, attempts, created_at, updated_at, cancel_requested, links]
      properties:
        id: {type: string}
        status: {$ref: '#/components/schemas/Status'}
        name: {type: string, description: "The case's name, when it has one."}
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
          description: While running (rotational iteration), updated at most every 0.2 s.
          properties:
            iteration: {type: integer}
            residual: {type: number, description: 'max |delta gamma| of the last iteration'}
            max_iterations: {type: integer}
        error: {type: string, description: Why the job failed (failed jobs only).}
        summary:
          type: object
          description: Coefficients of a succeeded job.
          properties:
            cl: {type: number}
            cd: {type: number}
            cm_le: {type: number}
            cm_c4: {type: number}
            converged: {type: boolean}
            iterations: {type: integer}
        solve_ms: {type: number, description: Wall time of the solve, milliseconds.}
        links: {$ref: '#/components/schemas/Links'}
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
      description: No such job or resource.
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
      description: The body is larger than --max-body.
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
      description: Draining after SIGTERM, or the database is locked; see Retry-After.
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
