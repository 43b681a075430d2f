// The endpoint adapters behind one interface: start(), send(records) -> acked_through,
// beacon(records)?, complete() -> {completionCode}.
import { collectorEndpoint } from './collector.js';
import { datapipeEndpoint } from './datapipe.js';
import { jatosEndpoint } from './jatos.js';
import { postMessageEndpoint } from './postmessage.js';
import { downloadEndpoint } from './download.js';

export function makeEndpoint(config) {
  switch (config.type) {
    case 'collector': return collectorEndpoint(config);
    case 'datapipe': return datapipeEndpoint(config);
    case 'jatos': return jatosEndpoint(config);
    case 'postmessage': return postMessageEndpoint(config);
    case 'download': return downloadEndpoint();
    default: throw new Error(`unknown endpoint type ${config.type}`);
  }
}
