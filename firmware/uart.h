/* The USART: 8N1 at BAUD, received bytes queued by the RX interrupt, sent bytes queued for the
 * data-register-empty interrupt. Neither queue allocates; a full queue drops and counts. */
#ifndef IBVS_FIRMWARE_UART_H
#define IBVS_FIRMWARE_UART_H

#include <stdint.h>

void uart_init(void);
/* Takes the oldest received byte into *byte; 0 if none is queued. */
uint8_t uart_receive(uint8_t* byte);
/* Whether a received byte is queued. */
uint8_t uart_pending(void);
/* Queues n bytes for sending, all or none; 0 if they do not fit. */
uint8_t uart_send(const uint8_t* bytes, uint8_t n);

#endif /* IBVS_FIRMWARE_UART_H */
